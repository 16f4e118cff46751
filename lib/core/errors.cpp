#include "core/errors.hpp"

#include <cstdio>

namespace rf {
namespace {

bool IsInputError(PetscErrorCode n) {
  switch (n) {
    case PETSC_ERR_USER_INPUT:
    case PETSC_ERR_ARG_OUTOFRANGE:
    case PETSC_ERR_ARG_WRONG:
    case PETSC_ERR_ARG_UNKNOWN_TYPE:
    case PETSC_ERR_ARG_INCOMP:
    case PETSC_ERR_FILE_OPEN:
    case PETSC_ERR_FILE_READ:
    case PETSC_ERR_FILE_UNEXPECTED:
      return true;
    default:
      return false;
  }
}

bool IsRuntimeError(PetscErrorCode n) {
  return n == PETSC_ERR_NOT_CONVERGED || n == PETSC_ERR_FP || n == PETSC_ERR_FILE_WRITE;
}

PetscErrorCode Handler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n,
                       PetscErrorType p, const char *mess, void *ctx) {
  if (IsInputError(n) || IsRuntimeError(n)) {
    if (p == PETSC_ERROR_INITIAL) {
      PetscMPIInt rank = 0;
      if (comm != MPI_COMM_NULL) MPI_Comm_rank(comm, &rank);
      if (rank == 0) {
        std::fprintf(stderr, "retinaflaps: error: %s\n", mess ? mess : "(no message)");
        std::fflush(stderr);
      }
    }
    return n;
  }
  return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
}

}  // namespace

PetscErrorCode PushErrorHandler() {
  PetscFunctionBeginUser;
  PetscCall(PetscPushErrorHandler(Handler, nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int ExitStatusFor(PetscErrorCode ierr) {
  if (!ierr) return kExitOk;
  if (IsInputError(ierr)) return kExitInput;
  return kExitRuntime;
}

}  // namespace rf
