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
    // The off-diagonal blocks: (a, b) assembled, (b, a) its transpose (J S is
    // symmetric, the kernels' overlaps and the smoothing's P B Q^T alike).
    const size_t k0 = entries_.size();
    a.AppendGram(b, c, 0, na, &entries_);
    const size_t k1 = entries_.size();
    entries_.reserve(2 * k1 - k0);
    for (size_t k = k0; k < k1; ++k) {
      const GramEntry e = entries_[k];
      entries_.push_back({e.col, e.row, e.value});
    }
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

PetscErrorCode JointForcing::Interpolate(const IBTransfer &a, const IBTransfer &b, Vec u, Vec v,
                                         std::vector<double> *J) {
  PetscFunctionBeginUser;
  std::vector<double> Jb;
  PetscCall(a.Interpolate(u, v, J));
  PetscCall(b.Interpolate(u, v, &Jb));
  J->insert(J->end(), Jb.begin(), Jb.end());
  PetscFunctionReturn(PETSC_SUCCESS);
}

void JointForcing::Solve(PetscInt na, PetscInt nb, const std::vector<double> &r, std::vector<double> *m) const {
  const PetscInt n = na + nb;
  m->assign(2 * n, 0.0);
  Eigen::VectorXd rc(n);
  for (int c = 0; c < 2; ++c) {
    for (PetscInt k = 0; k < n; ++k) rc[k] = r[2 * k + c];
    const Eigen::VectorXd mc = solver_[c]->solve(rc);
    for (PetscInt k = 0; k < n; ++k) (*m)[2 * k + c] = mc[k];
  }
}

PetscErrorCode JointForcing::SpreadIncrements(const IBTransfer &a, const std::vector<double> &dsa, const IBTransfer &b,
                                              const std::vector<double> &dsb, double dt, const std::vector<double> &m,
                                              Vec u, Vec v, std::vector<double> *Fa, std::vector<double> *Fb) const {
  PetscFunctionBeginUser;
  const PetscInt na = a.Points(), nb = b.Points();
  Fa->assign(2 * na, 0.0);
  Fb->assign(2 * nb, 0.0);
  for (PetscInt m2 = 0; m2 < 2 * na; ++m2) (*Fa)[m2] = m[m2] / (dt * dsa[m2 / 2]);
  for (PetscInt m2 = 0; m2 < 2 * nb; ++m2) (*Fb)[m2] = m[2 * na + m2] / (dt * dsb[m2 / 2]);
  PetscCall(a.Spread(0, na, Fa->data(), dsa.data(), u, v, dt));
  PetscCall(b.Spread(0, nb, Fb->data(), dsb.data(), u, v, dt));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode JointForcing::Apply(const IBTransfer &a, const std::vector<double> &dsa, const std::vector<double> &Ua,
                                   const IBTransfer &b, const std::vector<double> &dsb, const std::vector<double> &Ub,
                                   double dt, Vec u, Vec v, std::vector<double> *Fa, std::vector<double> *Fb,
                                   double *residual) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().wall_forcing, 0, 0, 0, 0));
  const PetscInt na = a.Points(), nb = b.Points();
  PetscCall(Interpolate(a, b, u, v, &J_));
  std::vector<double> r(2 * (na + nb)), m;
  double res = 0;
  for (PetscInt k = 0; k < 2 * na; ++k) r[k] = Ua[k] - J_[k];
  for (PetscInt k = 0; k < 2 * nb; ++k) r[2 * na + k] = Ub[k] - J_[2 * na + k];
  for (double x : r) res = std::fmax(res, std::fabs(x));
  *residual = res;
  Solve(na, nb, r, &m);
  PetscCall(SpreadIncrements(a, dsa, b, dsb, dt, m, u, v, Fa, Fb));
  PetscCall(PetscLogEventEnd(Events().wall_forcing, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
