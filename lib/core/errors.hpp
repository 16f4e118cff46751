// Error reporting policy of the application.
//
// Every error is printed once, as one line "retinaflaps: error: <message>", by
// the rank that raised it (rank 0 for errors every rank raises). Errors that
// are not about the input or the run also name the PETSc error code and the
// place; -run_traceback restores PETSc's full traceback. The exit status tells
// bad input (1) from a failed run or an internal error (2); see
// core/petsc_util.hpp.
#pragma once

#include "core/petsc_util.hpp"

namespace rf {

// Pushes the application's error handler on top of PETSc's.
PetscErrorCode PushErrorHandler();

// Exit status for an error code returned to main().
int ExitStatusFor(PetscErrorCode ierr);

}  // namespace rf
