// Regularised delta functions of the immersed-boundary method, chosen by name.
//
//   peskin4  Peskin's 4-point kernel (Peskin 2002, Acta Numerica 11, 479-517,
//            doi:10.1017/S0962492902000077), support |r| < 2:
//              phi(r) = (3 - 2|r| + sqrt(1 + 4|r| - 4 r^2)) / 8,        |r| <= 1,
//                       (5 - 2|r| - sqrt(-7 + 12|r| - 4 r^2)) / 8,      1 <= |r| <= 2.
//   roma3    the 3-point kernel of Roma, Peskin & Berger (1999, J. Comput. Phys.
//            153, 509-534, doi:10.1006/jcph.1999.6293), support |r| < 1.5:
//              phi(r) = (1 + sqrt(1 - 3 r^2)) / 3,                      |r| <= 1/2,
//                       (5 - 3|r| - sqrt(1 - 3 (1 - |r|)^2)) / 6,       1/2 <= |r| <= 3/2.
// Both satisfy, for every offset, sum_j phi(r - j) = 1 and sum_j (r - j) phi(r - j) = 0;
// in 2-D the kernel is the tensor product phi((x - X)/hx) phi((y - Y)/hy) / (hx hy).
#pragma once

#include <string>
#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

enum class KernelType { Peskin4, Roma3 };

struct DeltaKernel {
  KernelType type = KernelType::Peskin4;

  // phi(r), r in units of the grid spacing.
  double operator()(double r) const;
  // Half-width of the support in grid spacings (2 or 1.5).
  double HalfWidth() const { return type == KernelType::Peskin4 ? 2.0 : 1.5; }
  const char *Name() const { return type == KernelType::Peskin4 ? "peskin4" : "roma3"; }

  static std::vector<std::string> Names() { return {"peskin4", "roma3"}; }
  // The kernel called name; an input error naming option and choices otherwise.
  static PetscErrorCode FromName(MPI_Comm comm, const std::string &name, const char *option, DeltaKernel *k);
  // Reads -ib_kernel (default peskin4): the one registration of that option.
  static PetscErrorCode FromOptions(MPI_Comm comm, DeltaKernel *k);
};

}  // namespace rf
