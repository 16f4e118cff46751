#include "ib/joint_forcing.hpp"

#include <cmath>

#include "core/log_events.hpp"

namespace rf {

PetscErrorCode JointForcing::Factor(MPI_Comm comm, const IBTransfer &a, const IBTransfer &b, double reg) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().wall_forcing, 0, 0, 0, 0));
  PetscCall(PetscLogEventBegin(Events().joint_factor, 0, 0, 0, 0));
  const PetscInt na = a.Points(), n = na + b.Points();
  for (int c = 0; c < 2; ++c) {
    entries_.clear();
    a.AppendGram(a, c, 0, 0, &entries_);
    a.AppendGram(b, c, 0, na, &entries_);
    b.AppendGram(a, c, na, 0, &entries_);
    b.AppendGram(b, c, na, na, &entries_);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(entries_.size() + n);
    std::vector<double> diag(n, 0.0);
    for (const GramEntry &e : entries_) {
      t.emplace_back(e.row, e.col, e.value);
      if (e.row == e.col) diag[e.row] += e.value;
    }
    for (PetscInt k = 0; k < n; ++k) t.emplace_back(k, k, reg * diag[k]);
    PetscCall(FactorTriplets(comm, n, t, c, "the joint forcing's matrix", "raise -coupling_joint_regularization",
                             &solver_[c]));
  }
  PetscCall(PetscLogEventEnd(Events().joint_factor, 0, 0, 0, 0));
  PetscCall(PetscLogEventEnd(Events().wall_forcing, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode JointForcing::Apply(const IBTransfer &a, const std::vector<double> &dsa, const std::vector<double> &Ua,
                                   const IBTransfer &b, const std::vector<double> &dsb, const std::vector<double> &Ub,
                                   double dt, Vec u, Vec v, std::vector<double> *Fa, std::vector<double> *Fb,
                                   double *residual) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().wall_forcing, 0, 0, 0, 0));
  const PetscInt na = a.Points(), nb = b.Points(), n = na + nb;
  PetscCall(a.Interpolate(u, v, &Ja_));
  PetscCall(b.Interpolate(u, v, &Jb_));
  Fa->assign(2 * na, 0.0);
  Fb->assign(2 * nb, 0.0);
  double res = 0;
  for (int c = 0; c < 2; ++c) {
    Eigen::VectorXd r(n);
    for (PetscInt k = 0; k < na; ++k) r[k] = Ua[2 * k + c] - Ja_[2 * k + c];
    for (PetscInt k = 0; k < nb; ++k) r[na + k] = Ub[2 * k + c] - Jb_[2 * k + c];
    res = std::fmax(res, r.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd m = solver_[c]->solve(r);
    for (PetscInt k = 0; k < na; ++k) (*Fa)[2 * k + c] = m[k] / (dt * dsa[k]);
    for (PetscInt k = 0; k < nb; ++k) (*Fb)[2 * k + c] = m[na + k] / (dt * dsb[k]);
  }
  *residual = res;
  PetscCall(a.Spread(0, na, Fa->data(), dsa.data(), u, v, dt));
  PetscCall(b.Spread(0, nb, Fb->data(), dsb.data(), u, v, dt));
  PetscCall(PetscLogEventEnd(Events().wall_forcing, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
