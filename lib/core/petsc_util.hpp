// Small helpers shared by every module: PETSc 3.18 compatibility, error codes
// and the RAII owner of a PETSc object.
#pragma once

#include <petscsys.h>

#include <string>
#include <vector>

#ifndef PETSC_SUCCESS
  #define PETSC_SUCCESS 0  // introduced in PETSc 3.19
#endif

namespace rf {

// Error classes the application raises. The error handler (core/errors.hpp)
// prints these as one clear line instead of a PETSc traceback.
//   input   : a bad option value or an impossible set-up       (exit status 1)
//   runtime : a run that diverged or a solver that failed       (exit status 2)
constexpr PetscErrorCode kErrInput = PETSC_ERR_USER_INPUT;
constexpr PetscErrorCode kErrRuntime = PETSC_ERR_NOT_CONVERGED;

// Process exit statuses (documented in docs/OPTIONS.md).
constexpr int kExitOk = 0;
constexpr int kExitInput = 1;
constexpr int kExitRuntime = 2;
constexpr int kExitInterrupted = 3;  // stopped by a signal after writing a checkpoint

// The git revision of the source tree the binary was built from.
const char *GitRevision();

// printf-style formatting into a std::string.
std::string Format(const char *fmt, ...) PETSC_ATTRIBUTE_FORMAT(1, 2);

// Comma-separated list -> vector of strings (for error messages listing choices).
std::string Join(const std::vector<std::string> &items, const char *sep = ", ");

}  // namespace rf
