// A minimal test harness for the C++ unit tests (no external dependency).
// Checks record failures and go on; main() returns non-zero if any failed on
// any rank.
#pragma once

#include <petscsys.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/errors.hpp"

namespace rftest {

inline int &Failures() {
  static int n = 0;
  return n;
}

inline void Fail(const char *file, int line, const char *what, const char *detail) {
  int rank;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::printf("[rank %d] FAIL %s:%d: %s %s\n", rank, file, line, what, detail);
  std::fflush(stdout);
  ++Failures();
}

// Observed order of convergence from errors on grids refined by `ratio`.
inline std::vector<double> Orders(const std::vector<double> &err, double ratio) {
  std::vector<double> p;
  for (size_t k = 0; k + 1 < err.size(); ++k) p.push_back(std::log(err[k] / err[k + 1]) / std::log(ratio));
  return p;
}

// Runs body with errors returned silently (for tests of expected errors).
template <class F>
PetscErrorCode Quietly(F body) {
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  PetscErrorCode e = body();
  PetscPopErrorHandler();
  return e;
}

}  // namespace rftest

#define RF_CHECK(cond)                                                        \
  do {                                                                        \
    if (!(cond)) rftest::Fail(__FILE__, __LINE__, "check failed:", #cond);    \
  } while (0)

#define RF_CHECK_NEAR(a, b, tol)                                                                      \
  do {                                                                                                \
    const double _a = (a), _b = (b), _t = (tol);                                                      \
    if (!(std::fabs(_a - _b) <= _t)) {                                                                \
      char _buf[256];                                                                                 \
      std::snprintf(_buf, sizeof _buf, "(%s = %.15g, %s = %.15g, |diff| = %.3g > %.3g)", #a, _a, #b, _b, \
                    std::fabs(_a - _b), _t);                                                          \
      rftest::Fail(__FILE__, __LINE__, "values differ", _buf);                                        \
    }                                                                                                 \
  } while (0)

#define RF_CHECK_GE(a, b)                                                                             \
  do {                                                                                                \
    const double _a = (a), _b = (b);                                                                  \
    if (!(_a >= _b)) {                                                                                \
      char _buf[256];                                                                                 \
      std::snprintf(_buf, sizeof _buf, "(%s = %.6g < %s = %.6g)", #a, _a, #b, _b);                    \
      rftest::Fail(__FILE__, __LINE__, "too small", _buf);                                            \
    }                                                                                                 \
  } while (0)

// Defines main(): initialises PETSc, runs the test body (a function returning
// PetscErrorCode), and reports.
#define RF_TEST_MAIN(body)                                                        \
  int main(int argc, char **argv) {                                               \
    PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));                   \
    PetscCall(rf::PushErrorHandler());                                            \
    PetscErrorCode ierr = body();                                                 \
    int local = rftest::Failures() + (ierr ? 1 : 0), total = 0;                   \
    MPI_Allreduce(&local, &total, 1, MPI_INT, MPI_SUM, PETSC_COMM_WORLD);         \
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: %d failure(s)\n", #body, total)); \
    PetscCall(PetscFinalize());                                                   \
    return total ? 1 : 0;                                                         \
  }
