// Error reporting policy of the application.
//
// Errors the user can act on (a bad option, an impossible geometry, a diverging
// run) are printed as one line "retinaflaps: error: <message>" by rank 0 of the
// communicator that raised them; anything else keeps PETSc's traceback, which
// is what a developer needs. The process exit status tells the two apart
// (kExitInput, kExitRuntime in core/petsc_util.hpp).
#pragma once

#include "core/petsc_util.hpp"

namespace rf {

// Pushes the application's error handler on top of PETSc's.
PetscErrorCode PushErrorHandler();

// Exit status for an error code returned to main().
int ExitStatusFor(PetscErrorCode ierr);

}  // namespace rf
