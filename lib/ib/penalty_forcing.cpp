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
  comm_ = g.comm;
  PetscCall(DMCreateGlobalVector(g.da, &fx_));
  PetscCall(VecDuplicate(fx_, &fy_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PenaltyForcing::Factor(const IBTransfer &T, const std::vector<double> &ds, double alpha) {
  PetscFunctionBeginUser;
  if (factored_for_ == &T && factored_generation_ == T.Generation() && factored_alpha_ == alpha)
    PetscFunctionReturn(PETSC_SUCCESS);
  AssembleBD(T, ds);
  const PetscInt n = T.Points();
  for (int c = 0; c < 2; ++c) {
    // D + alpha D (B D), from the same B D as the Gram iteration.
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(BD_[c].nonZeros() + n);
    for (PetscInt k = 0; k < n; ++k)
      for (RowMajorSparse::InnerIterator e(BD_[c], k); e; ++e) t.emplace_back(k, e.col(), alpha * ds[k] * e.value());
    for (PetscInt k = 0; k < n; ++k) t.emplace_back(k, k, ds[k]);
    PetscCall(FactorTriplets(comm_, n, t, c, "the flaps' penalty forcing's matrix", "use -coupling_penalty_direct false",
                             &solver_[c]));
  }
  factored_for_ = &T;
  factored_generation_ = T.Generation();
  factored_alpha_ = alpha;
  PetscFunctionReturn(PETSC_SUCCESS);
}

void PenaltyForcing::AssembleBD(const IBTransfer &T, const std::vector<double> &ds) {
  if (bd_for_ == &T && bd_generation_ == T.Generation()) return;
  const PetscInt n = T.Points();
  std::vector<GramEntry> gram;
  for (int c = 0; c < 2; ++c) {
    gram.clear();
    T.AppendGram(T, c, 0, 0, &gram);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(gram.size());
    for (const GramEntry &e : gram) t.emplace_back(e.row, e.col, e.value * ds[e.col]);
    BD_[c].resize(n, n);
    BD_[c].setFromTriplets(t.begin(), t.end());
  }
  bd_for_ = &T;
  bd_generation_ = T.Generation();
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
  if (direct_) {
    PetscCall(Factor(T, ds, alpha));
    for (int c = 0; c < 2; ++c) {
      Eigen::VectorXd rhs(n);
      for (PetscInt k = 0; k < n; ++k) rhs[k] = ds[k] * c0_[2 * k + c];
      const Eigen::VectorXd g = solver_[c]->solve(rhs);
      for (PetscInt k = 0; k < n; ++k) (*G)[2 * k + c] = g[k];
    }
    const std::vector<double> JuStar = *W;
    PetscCall(T.Spread(0, n, G->data(), ds.data(), ustar, vstar, dt));  // u** = u* + dt S G
    PetscCall(T.Interpolate(ustar, vstar, W));
    double res = 0;
    for (PetscInt m = 0; m < 2 * n; ++m)
      res = std::fmax(res, std::fabs(c0_[m] - ((*G)[m] + alpha * ((*W)[m] - JuStar[m]) / dt)));
    last_iterations = 1;
    last_residual = norm0 > 0 ? res / norm0 : 0;
    PetscCall(PetscLogEventEnd(Events().flap_forcing, 0, 0, 0, 0));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  if (gram_iterations_) {
    AssembleBD(T, ds);
    r_.assign(2 * n, 0.0);
    for (int c = 0; c < 2; ++c)
      for (PetscInt k = 0; k < n; ++k)
        for (RowMajorSparse::InnerIterator e(BD_[c], k); e; ++e) r_[2 * k + c] += e.value();
  } else {
    PetscCall(T.RowSums(0, n, ds.data(), fx_, fy_, &r_));
  }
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
    if (gram_iterations_) {  // J u** += dt B D dG
      Eigen::VectorXd d(n);
      for (int c = 0; c < 2; ++c) {
        for (PetscInt k = 0; k < n; ++k) d[k] = dG_[2 * k + c];
        const Eigen::VectorXd JS = BD_[c] * d;
        for (PetscInt k = 0; k < n; ++k) (*W)[2 * k + c] += dt * JS[k];
      }
    } else {
      PetscCall(T.Spread(0, n, dG_.data(), ds.data(), ustar, vstar, dt));  // u* += dt S(dG)
      PetscCall(T.Interpolate(ustar, vstar, W));
    }
    last_iterations = it + 1;
  }
  if (gram_iterations_) {  // u** = u* + dt S G, and J u** from the grid
    PetscCall(T.Spread(0, n, G->data(), ds.data(), ustar, vstar, dt));
    PetscCall(T.Interpolate(ustar, vstar, W));
  }
  PetscCall(PetscLogEventEnd(Events().flap_forcing, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
