#include "core/errors.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

namespace rf {
namespace {

// PETSc's messages for a malformed option value name the value but not the
// option ("Input string abc has no numeric value"). Find the options holding
// that value, so that the message can name them.
std::string OptionsWithValue(const char *mess) {
  const char *prefixes[] = {"Input string ", "Unknown logical value: ", "Unable to find requested KSP type ",
                            "Unable to find requested PC type "};
  std::string value;
  for (const char *p : prefixes) {
    const char *at = std::strstr(mess, p);
    if (at) {
      std::istringstream in(at + std::strlen(p));
      in >> value;
      break;
    }
  }
  if (value.empty()) return "";
  char *all = nullptr;
  if (PetscOptionsGetAll(nullptr, &all) || !all) return "";
  std::istringstream in(all);
  std::string tok, last_name, names;
  while (in >> tok) {
    if (tok.size() > 1 && tok[0] == '-' && !(tok[1] >= '0' && tok[1] <= '9') && tok[1] != '.') {
      last_name = tok;
    } else if (tok == value && !last_name.empty()) {
      names += (names.empty() ? "" : ", ") + last_name;
    }
  }
  PetscFree(all);
  return names;
}

bool IsInputError(PetscErrorCode n) {
  switch (n) {
    case PETSC_ERR_USER_INPUT:
    case PETSC_ERR_USER:  // PETSc's code for an unknown choice of a list option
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

bool g_traceback = false;  // -run_traceback: PETSc's own handler

PetscErrorCode Handler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n,
                       PetscErrorType p, const char *mess, void *ctx) {
  if (g_traceback) return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
  if (p != PETSC_ERROR_INITIAL) return n;  // printed once, where it was raised
  PetscMPIInt rank = 0, size = 1, wrank = 0, wsize = 1;
  if (comm != MPI_COMM_NULL) {
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &wrank);
  MPI_Comm_size(MPI_COMM_WORLD, &wsize);
  // Option values are the same on every rank, so every rank raises the same
  // input error: rank 0 speaks for all. Other errors raised on one rank only
  // are printed by that rank, with its number.
  std::string where;
  if (size == 1 && wsize > 1) {
    if (IsInputError(n) && wrank != 0) return n;
    if (!IsInputError(n)) where = Format("[rank %d] ", (int)wrank);
  } else if (rank != 0) {
    return n;
  }
  const char *text = mess ? mess : "(no message)";
  const std::string opts = mess ? OptionsWithValue(mess) : "";
  std::string line_out = "retinaflaps: error: " + where;
  if (!opts.empty()) line_out += "bad value of option " + opts + ": ";
  line_out += text;
  if (!IsInputError(n) && !IsRuntimeError(n))
    line_out += Format(" [PETSc error %d in %s() at %s:%d; -run_traceback shows the PETSc traceback]", (int)n,
                       fun ? fun : "?", file ? file : "?", line);
  std::fprintf(stderr, "%s\n", line_out.c_str());
  std::fflush(stderr);
  return n;
}

}  // namespace

PetscErrorCode PushErrorHandler() {
  PetscFunctionBeginUser;
  PetscBool tb = PETSC_FALSE;
  PetscCall(PetscOptionsGetBool(nullptr, nullptr, "-run_traceback", &tb, nullptr));
  g_traceback = tb;
  PetscCall(PetscPushErrorHandler(Handler, nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int ExitStatusFor(PetscErrorCode ierr) {
  if (!ierr) return kExitOk;
  if (IsInputError(ierr)) return kExitInput;
  return kExitRuntime;
}

}  // namespace rf
