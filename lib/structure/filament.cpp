#include "structure/filament.hpp"

#include <cmath>

namespace rf {

PetscErrorCode Filament::Init(MPI_Comm comm, const std::string &nm, const std::vector<double> &X0, double g,
                              BaseCondition b, const Eigen::Vector2d &t0) {
  PetscFunctionBeginUser;
  name = nm;
  n_ = (PetscInt)(X0.size() / 2);
  PetscCheck(n_ >= 8, comm, kErrInput, "filament '%s' has %d points; at least 8 are needed", nm.c_str(), (int)n_);
  PetscCheck(g > 0, comm, kErrInput, "filament '%s': the bending stiffness gamma must be positive (got %g)", nm.c_str(), g);
  ds_ = 1.0 / (n_ - 1);
  gamma = g;
  base = b;
  tangent0 = t0.normalized();
  X = X0;
  X_old = X0;
  Y = X0;
  V.assign(2 * n_, 0.0);
  T.assign(n_ - 1, 0.0);
  F.assign(2 * n_, 0.0);
  feedback_integral.assign(2 * n_, 0.0);
  U_ib.assign(2 * n_, 0.0);
  q_.assign(2 * (n_ - 1), 0.0);
  PetscCheck(LengthError() < 1e-9, comm, kErrInput,
             "filament '%s': the initial edges are not of length 1/(n-1) (max |X_s.X_s - 1| = %g)", nm.c_str(),
             LengthError());
  // D4 over the unknowns 1 .. n-1 with the ghost nodes eliminated.
  const PetscInt m = n_ - 1;
  std::vector<Eigen::Triplet<double>> trip;
  D4const_ = Eigen::MatrixXd::Zero(m, 2);
  const double st[5] = {1, -4, 6, -4, 1};
  for (PetscInt k = 1; k <= m; ++k) {
    for (int q = 0; q < 5; ++q) {
      const Ext e = Extended(k - 2 + q);
      for (const auto &c : e.c) trip.emplace_back(k - 1, c.first, st[q] * c.second);
      D4const_(k - 1, 0) += st[q] * e.cx0;
      D4const_(k - 1, 1) += st[q] * e.ct;
    }
  }
  D4_.resize(m, m);
  D4_.setFromTriplets(trip.begin(), trip.end());  // duplicates are summed
  PetscFunctionReturn(PETSC_SUCCESS);
}

Filament::Ext Filament::Extended(PetscInt j) const {
  Ext e;
  auto add = [&](const Ext &a, double w) {
    for (const auto &c : a.c) e.c.emplace_back(c.first, w * c.second);
    e.cx0 += w * a.cx0;
    e.ct += w * a.ct;
  };
  if (j >= 1 && j <= n_ - 1) {
    e.c.emplace_back(j - 1, 1.0);
  } else if (j == 0) {
    e.cx0 = 1.0;
  } else if (j == -1) {
    if (base == BaseCondition::Clamped) {  // X_s(0) = tau0: X_{-1} = X_1 - 2 ds tau0
      e.c.emplace_back(0, 1.0);
      e.ct = -2.0;
    } else {  // X_ss(0) = 0: X_{-1} = 2 X_0 - X_1
      e.cx0 = 2.0;
      e.c.emplace_back(0, -1.0);
    }
  } else if (j == n_) {  // X_ss(1) = 0
    add(Extended(n_ - 1), 2.0);
    add(Extended(n_ - 2), -1.0);
  } else if (j == n_ + 1) {  // X_sss(1) = 0
    add(Extended(n_ - 1), 4.0);
    add(Extended(n_ - 2), -4.0);
    add(Extended(n_ - 3), 1.0);
  }
  return e;
}

PetscErrorCode Filament::Factor(double c, double diag, double stiffness) {
  PetscFunctionBeginUser;
  Eigen::SparseMatrix<double> A = D4_ * (c * stiffness / std::pow(ds_, 4));
  for (PetscInt k = 0; k < n_ - 1; ++k) A.coeffRef(k, k) += diag;
  // Its inverse, dense (at most a few hundred unknowns): every solve is then
  // one matrix product, also with the many right sides of PredictResponse
  // (a sparse LU's solves cost 2.8 % of the production case's step on 1 rank,
  // by perf, mostly their overhead at 30 unknowns).
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu{Eigen::MatrixXd(A)};
  inv_ = lu.inverse();
  PetscCheck(inv_.allFinite() && lu.rcond() > 1e-14, PETSC_COMM_SELF, kErrRuntime,
             "filament '%s': factorisation of the bending matrix failed (singular)", name.c_str());
  c_factored_ = c;
  diag_factored_ = diag;
  stiffness_factored_ = stiffness;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Filament::Predict(double dt, const Eigen::Vector2d &base_new, const std::vector<double> &f,
                                 double kappa, const std::vector<double> &U_target, const Eigen::Vector2d &tip) {
  PetscFunctionBeginUser;
  std::vector<double> Xs(2 * n_), v0(2 * n_);
  double a;  // X_t^{n+1} = a Y + v0 (the formula of Commit())
  if (steps == 0) {
    c_ = 0.5 * dt * dt;
    for (PetscInt k = 0; k < 2 * n_; ++k) Xs[k] = X[k] + dt * V[k];
    a = 1.0 / dt;
    for (PetscInt k = 0; k < 2 * n_; ++k) v0[k] = -X[k] / dt;
  } else {
    const double h1 = dt, h0 = dt_old_, r = h1 / h0;
    if (time_order == 2 && steps >= 2 && X_old2.size() == X.size()) {
      // w: the second derivative at t^{n+1} of the cubic through the four levels
      // (exact for cubics: sum_j w_j tau_j^k = k! delta_k2, tau_j = t_j - t^{n+1}).
      const double tau[4] = {0.0, -h1, -(h1 + h0), -(h1 + h0 + dt_old2_)};
      Eigen::Matrix4d V;
      for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 4; ++j) V(k, j) = std::pow(tau[j], k);
      const Eigen::Vector4d w = V.fullPivLu().solve(Eigen::Vector4d(0, 0, 2, 0));
      c_ = 1.0 / w[0];
      for (PetscInt k = 0; k < 2 * n_; ++k) Xs[k] = -c_ * (w[1] * X[k] + w[2] * X_old[k] + w[3] * X_old2[k]);
    } else {
      c_ = 0.5 * h1 * (h1 + h0);
      for (PetscInt k = 0; k < 2 * n_; ++k) Xs[k] = X[k] + r * (X[k] - X_old[k]);
    }
    a = (2 * h1 + h0) / (h1 * (h1 + h0));
    const double b = (h1 + h0) / (h0 * h1), cc = h1 / (h0 * (h1 + h0));
    for (PetscInt k = 0; k < 2 * n_; ++k) v0[k] = -b * X[k] + cc * X_old[k];
  }
  a_ = a;
  const double diag = 1.0 + c_ * kappa * a;
  const double stiffness = gamma + bending_damping * a;  // the damping's implicit part, eta D4 (a Y)
  c_proj_ = c_ / diag;
  if (std::fabs(c_ - c_factored_) > 1e-12 * c_ || std::fabs(diag - diag_factored_) > 1e-12 * diag ||
      std::fabs(stiffness - stiffness_factored_) > 1e-12 * stiffness)
    PetscCall(Factor(c_, diag, stiffness));
  // The constraint forces (tension, and the tip spring of FilamentSystem) are
  // left to the projection; tip holds any other point force on the free end.
  const PetscInt m = n_ - 1;
  Eigen::MatrixXd R(m, 2);
  for (PetscInt k = 1; k < n_; ++k) {
    for (int d = 0; d < 2; ++d) {
      const double ut = U_target.empty() ? 0.0 : U_target[2 * k + d];
      double acc = f[2 * k + d] + kappa * (ut - v0[2 * k + d]);
      if (k == n_ - 1) acc += 2.0 * tip[d] / ds_;
      R(k - 1, d) = Xs[2 * k + d] + c_ * acc;
    }
  }
  std::fill(T.begin(), T.end(), 0.0);  // the projection accumulates T^{n+1}
  const double s = c_ * gamma / std::pow(ds_, 4);
  const Eigen::Vector2d dtau = ds_ * tangent0;
  for (PetscInt k = 0; k < m; ++k)
    for (int d = 0; d < 2; ++d) R(k, d) -= s * (D4const_(k, 0) * base_new[d] + D4const_(k, 1) * dtau[d]);
  if (bending_damping > 0) {
    // -c eta D4 X_t^{n+1} with X_t^{n+1} = a Y + v0: the a Y part is in the
    // matrix (with the base's a Y_0 = a base_new); here the v0 part, and the
    // base's a base_new. The clamping direction is fixed: its rate is 0.
    const double se = c_ * bending_damping / std::pow(ds_, 4);
    Eigen::MatrixXd v0u(m, 2);
    for (PetscInt k = 1; k < n_; ++k)
      for (int d = 0; d < 2; ++d) v0u(k - 1, d) = v0[2 * k + d];
    const Eigen::MatrixXd Dv0 = D4_ * v0u;
    for (PetscInt k = 0; k < m; ++k)
      for (int d = 0; d < 2; ++d)
        R(k, d) -= se * (Dv0(k, d) + D4const_(k, 0) * (a * base_new[d] + v0[d]));
  }
  const Eigen::MatrixXd Yu = inv_ * R;
  Y.resize(2 * n_);
  Y[0] = base_new[0];
  Y[1] = base_new[1];
  for (PetscInt k = 1; k < n_; ++k) {
    Y[2 * k] = Yu(k - 1, 0);
    Y[2 * k + 1] = Yu(k - 1, 1);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

void Filament::ConstraintRows(std::vector<double> *lo, std::vector<double> *di, std::vector<double> *up,
                              std::vector<double> *rhs) {
  const PetscInt ne = n_ - 1;
  lo->assign(ne, 0.0);
  di->assign(ne, 0.0);
  up->assign(ne, 0.0);
  rhs->assign(ne, 0.0);
  std::vector<double> E(2 * ne);
  for (PetscInt e = 0; e < ne; ++e) {
    E[2 * e] = Y[2 * e + 2] - Y[2 * e];
    E[2 * e + 1] = Y[2 * e + 3] - Y[2 * e + 1];
  }
  // Gauss-Newton: the constraint forces act along the edges of the iterate.
  for (PetscInt e = 0; e < 2 * ne; ++e) q_[e] = E[e] / ds_;
  const double C = 2.0 * c_proj_ / ds_;
  for (PetscInt e = 0; e < ne; ++e) {
    const double we = Weight(e), we1 = Weight(e + 1);
    auto dot = [&](PetscInt f) { return E[2 * e] * q_[2 * f] + E[2 * e + 1] * q_[2 * f + 1]; };
    if (e >= 1) (*lo)[e] = C * we * dot(e - 1);
    (*di)[e] = -C * (we + we1) * dot(e);
    if (e + 1 <= ne - 1) (*up)[e] = C * we1 * dot(e + 1);
    (*rhs)[e] = -(E[2 * e] * E[2 * e] + E[2 * e + 1] * E[2 * e + 1] - ds_ * ds_);
  }
}

void Filament::TensionDisplacement(const std::vector<double> &dT, const Eigen::Vector2d &tip_disp,
                                   std::vector<double> *dY) const {
  const PetscInt ne = n_ - 1;
  std::vector<double> &D = *dY;
  for (PetscInt k = 1; k < n_; ++k) {
    const double w = Weight(k);
    for (int d = 0; d < 2; ++d) {
      const double a = (k <= ne - 1) ? dT[k] * q_[2 * k + d] : 0.0;
      D[2 * k + d] += c_proj_ * w * (a - dT[k - 1] * q_[2 * (k - 1) + d]) / ds_;
    }
  }
  D[2 * (n_ - 1)] += tip_disp[0];
  D[2 * (n_ - 1) + 1] += tip_disp[1];
}

void Filament::ApplyTension(const std::vector<double> &dT, const Eigen::Vector2d &tip_disp) {
  TensionDisplacement(dT, tip_disp, &Y);
  for (PetscInt e = 0; e < n_ - 1; ++e) T[e] += dT[e];
}

void Filament::PredictResponse(const std::vector<double> &da, std::vector<double> *dY) const {
  Eigen::MatrixXd out;
  PredictResponse(Eigen::Map<const Eigen::MatrixXd>(da.data(), 2 * n_, 1), &out);
  dY->assign(out.data(), out.data() + 2 * n_);
}

void Filament::PredictResponse(const Eigen::MatrixXd &da, Eigen::MatrixXd *dY) const {
  const PetscInt m = n_ - 1;
  const Eigen::Index K = da.cols();
  Eigen::MatrixXd R(m, 2 * K);  // columns (x, y) of each change
  for (Eigen::Index c = 0; c < K; ++c)
    for (PetscInt k = 1; k < n_; ++k)
      for (int d = 0; d < 2; ++d) R(k - 1, 2 * c + d) = c_ * da(2 * k + d, c);
  const Eigen::MatrixXd Yu = inv_ * R;
  dY->setZero(2 * n_, K);
  for (Eigen::Index c = 0; c < K; ++c)
    for (PetscInt k = 1; k < n_; ++k)
      for (int d = 0; d < 2; ++d) (*dY)(2 * k + d, c) = Yu(k - 1, 2 * c + d);
}

double Filament::MaxEdgeError(const std::vector<double> &P) const {
  double r = 0;
  for (PetscInt e = 0; e < n_ - 1; ++e) {
    const double ex = P[2 * e + 2] - P[2 * e], ey = P[2 * e + 3] - P[2 * e + 1];
    r = std::fmax(r, std::fabs((ex * ex + ey * ey) / (ds_ * ds_) - 1.0));
  }
  return r;
}

double Filament::ConstraintResidual() const { return MaxEdgeError(Y); }

std::vector<double> Filament::TrialVelocity(double dt) const {
  std::vector<double> v(2 * n_);
  if (steps == 0) {
    for (PetscInt k = 0; k < 2 * n_; ++k) v[k] = (Y[k] - X[k]) / dt;
  } else {
    const double h1 = dt, h0 = dt_old_;
    const double a = (2 * h1 + h0) / (h1 * (h1 + h0)), b = (h1 + h0) / (h0 * h1), c = h1 / (h0 * (h1 + h0));
    for (PetscInt k = 0; k < 2 * n_; ++k) v[k] = a * Y[k] - b * X[k] + c * X_old[k];
  }
  return v;
}

void Filament::Commit(double dt) {
  V = TrialVelocity(dt);
  X_old2 = X_old;
  dt_old2_ = dt_old_;
  X_old = X;
  X = Y;
  dt_old_ = dt;
  ++steps;
}

void Filament::SaveState(StateBag *bag, const std::string &p) const {
  bag->Put(p + "X", X);
  bag->Put(p + "X_old", X_old);
  bag->Put(p + "V", V);
  bag->Put(p + "T", T);
  bag->Put(p + "F", F);
  bag->Put(p + "feedback_integral", feedback_integral);
  bag->Put(p + "U_ib", U_ib);
  bag->Put(p + "steps", (double)steps);
  bag->Put(p + "dt_old", dt_old_);
  if (X_old2.size() == X.size()) {
    bag->Put(p + "X_old2", X_old2);
    bag->Put(p + "dt_old2", dt_old2_);
  }
}

PetscErrorCode Filament::LoadState(MPI_Comm comm, const StateBag &bag, const std::string &p) {
  PetscFunctionBeginUser;
  PetscCall(bag.Get(comm, p + "X", &X));
  PetscCheck((PetscInt)X.size() == 2 * n_, comm, kErrInput,
             "the checkpoint's flap '%s' has %d points; the options give %d", name.c_str(), (int)(X.size() / 2), (int)n_);
  PetscCall(bag.Get(comm, p + "X_old", &X_old));
  PetscCall(bag.Get(comm, p + "V", &V));
  PetscCall(bag.Get(comm, p + "T", &T));
  PetscCall(bag.Get(comm, p + "F", &F));
  PetscCall(bag.Get(comm, p + "feedback_integral", &feedback_integral));
  PetscCall(bag.Get(comm, p + "U_ib", &U_ib));
  PetscCall(bag.GetAs(comm, p + "steps", &steps));
  PetscCall(bag.Get(comm, p + "dt_old", &dt_old_));
  X_old2.clear();  // a checkpoint without it: the next step takes the three-level formula
  dt_old2_ = 0;
  if (bag.Has(p + "X_old2")) {
    PetscCall(bag.Get(comm, p + "X_old2", &X_old2));
    PetscCall(bag.Get(comm, p + "dt_old2", &dt_old2_));
  }
  Y = X;
  c_factored_ = diag_factored_ = -1;  // refactor at the next step
  PetscFunctionReturn(PETSC_SUCCESS);
}

double Filament::LengthError() const { return MaxEdgeError(X); }

std::vector<double> Filament::NodeTension() const {
  std::vector<double> t(n_, 0.0);
  t[0] = T[0];
  for (PetscInt k = 1; k < n_ - 1; ++k) t[k] = 0.5 * (T[k - 1] + T[k]);
  t[n_ - 1] = 0.5 * T[n_ - 2];
  return t;
}

std::vector<double> Filament::Weights() const {
  std::vector<double> w(n_, ds_);
  w[0] = w[n_ - 1] = 0.5 * ds_;
  return w;
}

}  // namespace rf
