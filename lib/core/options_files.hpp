// Checks, before PETSc starts, that every options file named on the command
// line (-options_file F) and, recursively, inside those files exists and can be
// read. PETSc would abort on a missing file with a long traceback; this gives
// one clear line instead.
#pragma once

#include "core/petsc_util.hpp"

namespace rf {

// This process's rank from the MPI launcher's environment (0 without one), for
// what is said or written before MPI_Init.
int LauncherRank();

// Returns 0 if every file is readable and every line of each is an option
// (-name [value]), a comment or blank, and every argument on the command line
// is an option name or the value that follows one; otherwise prints one error
// line (on the first MPI rank only, as MPI is not yet initialised; files with
// the line number) and returns non-zero.
int CheckOptionsFiles(int argc, char **argv);

// The application's integer options (and the PETSc ones it sets): each value
// must be an integer that fits in PetscInt, checked in 64 bits before PETSc
// reads it (PETSc would wrap 99999999999 silently). An input error naming
// the option otherwise. Collective (the same check on every rank).
PetscErrorCode CheckIntegerOptions(MPI_Comm comm);

}  // namespace rf
