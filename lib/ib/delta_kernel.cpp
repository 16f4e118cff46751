#include "ib/delta_kernel.hpp"

#include <cmath>

namespace rf {

double DeltaKernel::operator()(double r) const {
  const double a = std::fabs(r);
  if (type == KernelType::Peskin4) {
    if (a <= 1.0) return (3.0 - 2.0 * a + std::sqrt(1.0 + 4.0 * a - 4.0 * a * a)) / 8.0;
    if (a < 2.0) return (5.0 - 2.0 * a - std::sqrt(std::fmax(0.0, -7.0 + 12.0 * a - 4.0 * a * a))) / 8.0;
    return 0.0;
  }
  if (a <= 0.5) return (1.0 + std::sqrt(1.0 - 3.0 * a * a)) / 3.0;
  if (a < 1.5) return (5.0 - 3.0 * a - std::sqrt(std::fmax(0.0, 1.0 - 3.0 * (1.0 - a) * (1.0 - a)))) / 6.0;
  return 0.0;
}

PetscErrorCode DeltaKernel::FromName(MPI_Comm comm, const std::string &name, const char *option, DeltaKernel *k) {
  PetscFunctionBeginUser;
  if (name == "peskin4") k->type = KernelType::Peskin4;
  else if (name == "roma3") k->type = KernelType::Roma3;
  else SETERRQ(comm, kErrInput, "unknown kernel '%s' for %s; valid kernels: %s", name.c_str(), option, Join(Names()).c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DeltaKernel::FromOptions(MPI_Comm comm, DeltaKernel *k) {
  PetscFunctionBeginUser;
  char name[64] = "peskin4";
  PetscOptionsBegin(comm, nullptr, "Immersed boundary", nullptr);
  PetscCall(PetscOptionsString("-ib_kernel", "Regularised delta function: peskin4 or roma3", "docs/OPTIONS.md", name, name,
                               sizeof name, nullptr));
  PetscOptionsEnd();
  PetscCall(FromName(comm, name, "-ib_kernel", k));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
