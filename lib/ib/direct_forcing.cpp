#include "ib/direct_forcing.hpp"

#include <cmath>

#include "core/log_events.hpp"

namespace rf {

DirectForcing::~DirectForcing() {
  (void)VecDestroy(&fx_);
  (void)VecDestroy(&fy_);
}

PetscErrorCode DirectForcing::Create(const StaggeredGrid &g) {
  PetscFunctionBeginUser;
  PetscCall(DMCreateGlobalVector(g.da, &fx_));
  PetscCall(VecDuplicate(fx_, &fy_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DirectForcing::Apply(const IBTransfer &T, PetscInt offset, PetscInt count, const std::vector<double> &ds,
                                    const std::vector<double> &U_target, double dt, PetscInt iterations, Vec ustar,
                                    Vec vstar, std::vector<double> *F, double *residual) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().wall_forcing, 0, 0, 0, 0));
  F->assign(2 * count, 0.0);
  *residual = 0;
  dF_.assign(2 * count, 0.0);
  if (iterations > 0) PetscCall(T.RowSums(offset, count, ds.data(), fx_, fy_, &rowsum_));
  for (PetscInt it = 0; it < iterations; ++it) {
    PetscCall(T.InterpolateRange(ustar, vstar, offset, count, &U_));
    double res = 0;
    for (PetscInt m = 0; m < 2 * count; ++m) {
      const double r = U_target[m] - U_[m];
      res = std::fmax(res, std::fabs(r));
      dF_[m] = r / (dt * rowsum_[m]);
      (*F)[m] += dF_[m];
    }
    *residual = res;
    PetscCall(T.Spread(offset, count, dF_.data(), ds.data(), ustar, vstar, dt));  // u* += dt S(dF)
  }
  PetscCall(PetscLogEventEnd(Events().wall_forcing, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
