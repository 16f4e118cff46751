// Delta kernels: the moment conditions at many offsets (sum 1, first moment 0),
// Peskin's sum-of-squares condition (3/8), support, symmetry, and the choice by name.
#include <cmath>

#include "ib/delta_kernel.hpp"
#include "testing.hpp"

using rf::DeltaKernel;
using rf::KernelType;

static PetscErrorCode TestKernels() {
  PetscFunctionBeginUser;
  for (KernelType type : {KernelType::Peskin4, KernelType::Roma3}) {
    DeltaKernel k;
    k.type = type;
    double worst0 = 0, worst1 = 0, worst2 = 0;
    for (int n = 0; n <= 1000; ++n) {
      const double r = -1.0 + 2.0 * n / 1000;  // offsets of a point from the grid
      double m0 = 0, m1 = 0, m2 = 0;
      for (int j = -5; j <= 5; ++j) {
        const double w = k(r - j);
        m0 += w;
        m1 += (r - j) * w;
        m2 += w * w;
      }
      worst0 = std::fmax(worst0, std::fabs(m0 - 1));
      worst1 = std::fmax(worst1, std::fabs(m1));
      if (type == KernelType::Peskin4) worst2 = std::fmax(worst2, std::fabs(m2 - 3.0 / 8));
      RF_CHECK_NEAR(k(r), k(-r), 1e-15);
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: max |sum phi - 1| = %.2e, max |sum r phi| = %.2e, max |sum phi^2 - 3/8| = %.2e\n",
                          k.Name(), worst0, worst1, worst2));
    RF_CHECK(worst0 < 1e-14);
    RF_CHECK(worst1 < 1e-14);
    RF_CHECK(worst2 < 1e-14);
    RF_CHECK(k(k.HalfWidth()) == 0.0);
    RF_CHECK(k(k.HalfWidth() - 1e-6) > 0.0);
    RF_CHECK(k(k.HalfWidth() + 0.1) == 0.0);
  }
  DeltaKernel k;
  PetscCall(DeltaKernel::FromName(PETSC_COMM_WORLD, "roma3", "-ib_kernel", &k));
  RF_CHECK(k.type == KernelType::Roma3);
  PetscErrorCode e = rftest::Quietly([&] { return DeltaKernel::FromName(PETSC_COMM_WORLD, "gauss", "-ib_kernel", &k); });
  RF_CHECK(e == rf::kErrInput);
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestKernels)
