// Checks, before PETSc starts, that every options file named on the command
// line (-options_file F) and, recursively, inside those files exists and can be
// read. PETSc would abort on a missing file with a long traceback; this gives
// one clear line instead.
#pragma once

namespace rf {

// Returns 0 if every file is readable; otherwise prints one error line (on the
// first MPI rank only, as MPI is not yet initialised) and returns non-zero.
int CheckOptionsFiles(int argc, char **argv);

}  // namespace rf
