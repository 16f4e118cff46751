#include "ib/penalty_forcing.hpp"

#include <cmath>

#include "core/log_events.hpp"

namespace rf {

PenaltyForcing::~PenaltyForcing() {
  (void)VecDestroy(&fx_);
  (void)VecDestroy(&fy_);
}

PetscErrorCode PenaltyForcing::Create(const StaggeredGrid &g) {
  PetscFunctionBeginUser;
  PetscCall(DMCreateGlobalVector(g.da, &fx_));
  PetscCall(VecDuplicate(fx_, &fy_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PenaltyForcing::Apply(const IBTransfer &T, const std::vector<double> &ds, const std::vector<double> &V,
                                     const std::vector<double> &I, double eps, double beta1, double beta2, double dt,
                                     PetscInt max_iterations, double rtol, Vec ustar, Vec vstar,
                                     std::vector<double> *G, std::vector<double> *W) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().flap_forcing, 0, 0, 0, 0));
  const PetscInt n = T.Points();
  const double alpha = -dt * eps * beta2;  // > 0
  // c0 = eps [beta1 I + beta2 (J u* - V)], the explicit force.
  PetscCall(T.Interpolate(ustar, vstar, W));
  c0_.resize(2 * n);
  for (PetscInt m = 0; m < 2 * n; ++m) c0_[m] = eps * (beta1 * I[m] + beta2 * ((*W)[m] - V[m]));
  G->assign(2 * n, 0.0);
  double norm0 = 0;
  for (double c : c0_) norm0 = std::fmax(norm0, std::fabs(c));
  PetscCall(T.RowSums(0, n, ds.data(), fx_, fy_, &r_));
  dG_.assign(2 * n, 0.0);
  // Iterate G += D^{-1} (c0 - (I + alpha J S) G); u** = u* + dt S G is kept
  // current, so that (J S) G = (J u** - J u*) / dt costs one interpolation.
  std::vector<double> JuStar = *W;
  last_iterations = 0;
  last_residual = 0;
  for (PetscInt it = 0; it <= max_iterations; ++it) {
    double res = 0;
    for (PetscInt m = 0; m < 2 * n; ++m) {
      const double JSG = ((*W)[m] - JuStar[m]) / dt;
      dG_[m] = c0_[m] - ((*G)[m] + alpha * JSG);
      res = std::fmax(res, std::fabs(dG_[m]));
    }
    last_residual = norm0 > 0 ? res / norm0 : 0;
    if (last_residual < rtol || it == max_iterations) break;
    for (PetscInt m = 0; m < 2 * n; ++m) {
      dG_[m] /= 1.0 + alpha * r_[m];
      (*G)[m] += dG_[m];
    }
    PetscCall(T.Spread(0, n, dG_.data(), ds.data(), ustar, vstar, dt));  // u* += dt S(dG)
    PetscCall(T.Interpolate(ustar, vstar, W));
    last_iterations = it + 1;
  }
  PetscCall(PetscLogEventEnd(Events().flap_forcing, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
