#include "coupling/constraint.hpp"

#include <cmath>

#include "core/log_events.hpp"

namespace rf {

namespace {
constexpr double kExtrapolation = 0.5;  // theta of the initial guess (AfterPredictor)
// The regularisation of the kept products' fit, relative (BuildRecycled):
// 1e-2, 1e-3, 1e-4 gave 2.02, 1.82, 1.81 GMRES iterations per step in the
// production case at dt 5.2e-4.
constexpr double kRecycledReg = 1e-3;
}  // namespace

PetscErrorCode ConstraintOptions::SetFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, nullptr, "Constraint coupling (-wall_treatment boundary; KSP options: -constraint_ksp_*)",
                    nullptr);
  PetscCall(PetscOptionsReal("-constraint_tol", "Largest slip |J u - V| over every Lagrangian point (velocity scale U)",
                             "docs/OPTIONS.md", tol, &tol, nullptr));
  PetscCall(PetscOptionsInt("-constraint_newton_max", "Newton iterations of the constraint solve per step", "docs/OPTIONS.md",
                            newton_max, &newton_max, nullptr));
  PetscCall(PetscOptionsInt("-constraint_pc_interval",
                            "Steps between rebuilds of the flaps' block of the preconditioner (also rebuilt when the "
                            "tip spring goes taut or slack)",
                            "docs/OPTIONS.md", pc_interval, &pc_interval, nullptr));
  PetscCall(PetscOptionsInt("-constraint_recycle",
                            "Products of the previous steps kept for the preconditioner (0: none; the solution then "
                            "agrees between rank counts to round-off, else to the solve's tolerance)",
                            "docs/OPTIONS.md", recycle, &recycle, nullptr));
  PetscCall(PetscOptionsInt("-constraint_startup_levels",
                            "The first step from rest in sub-steps h/2^L, h/2^L, h/2^(L-1), ..., h/2 (the wall starts "
                            "at full speed: the impulse of the first instants; 0: one step)",
                            "docs/OPTIONS.md", startup_levels, &startup_levels, nullptr));
  PetscOptionsEnd();
  PetscCheck(startup_levels >= 0 && startup_levels <= 20, comm, kErrInput,
             "-constraint_startup_levels must lie in [0, 20] (got %" PetscInt_FMT ")", startup_levels);
  PetscCheck(tol > 0 && tol < 1, comm, kErrInput, "-constraint_tol must lie in (0, 1) (got %g)", tol);
  PetscCheck(newton_max >= 1, comm, kErrInput, "-constraint_newton_max must be at least 1 (got %" PetscInt_FMT ")",
             newton_max);
  PetscCheck(recycle >= 0 && recycle <= 256, comm, kErrInput,
             "-constraint_recycle must lie in [0, 256] (got %" PetscInt_FMT ")", recycle);
  PetscCheck(pc_interval >= 1, comm, kErrInput, "-constraint_pc_interval must be at least 1 (got %" PetscInt_FMT ")",
             pc_interval);
  PetscFunctionReturn(PETSC_SUCCESS);
}

ConstraintCoupling::~ConstraintCoupling() {
  (void)VecDestroy(&fx_);
  (void)VecDestroy(&fy_);
  (void)VecDestroy(&kx_);
  (void)VecDestroy(&kb_);
  (void)MatDestroy(&A_);
  (void)KSPDestroy(&ksp_);
  for (std::vector<Vec> *pool : {&kwu_, &kwv_, &kphi_})
    for (Vec &x : *pool) (void)VecDestroy(&x);
}

PetscErrorCode ConstraintCoupling::RecordProduct(const double *z) {
  PetscFunctionBeginUser;
  if (kused_ == kwu_.size()) {
    Vec a, b, c;
    PetscCall(VecDuplicate(fx_, &a));
    PetscCall(VecDuplicate(fy_, &b));
    PetscCall(VecDuplicate(tg_.fluid->FieldPotential(), &c));
    kwu_.push_back(a);
    kwv_.push_back(b);
    kphi_.push_back(c);
    kz_.emplace_back();
    kaz_.emplace_back();
    kjx_.emplace_back();
  }
  // Kept by exchanging the fields with the pool's (no copy): the work
  // fields are overwritten by the next product (ProjectForces).
  std::swap(fx_, kwu_[kused_]);
  std::swap(fy_, kwv_[kused_]);
  tg_.fluid->ExchangeFieldPotential(&kphi_[kused_]);
  kz_[kused_].assign(z, z + 2 * Points());
  ++kused_;
  PetscFunctionReturn(PETSC_SUCCESS);
}

bool ConstraintCoupling::FitLocal(const double *delta, std::vector<double> *c) const {
  const Eigen::Index m = 2 * (Eigen::Index)Points(), k = (Eigen::Index)kused_;
  c->assign(kused_, 0.0);
  if (k == 0) return false;
  const Eigen::Map<const Eigen::VectorXd> d(delta, m);
  Eigen::MatrixXd Z(m, k);
  for (Eigen::Index j = 0; j < k; ++j) Z.col(j) = Eigen::Map<const Eigen::VectorXd>(kz_[j].data(), m);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Z);
  const Eigen::VectorXd y = qr.solve(d);
  const double err = (Z * y - d).norm();
  for (Eigen::Index j = 0; j < k; ++j) (*c)[j] = y[j];
  return std::isfinite(err) && err <= 1e-10 * d.norm();
}

PetscErrorCode ConstraintCoupling::FitProducts(const std::vector<double> &delta, std::vector<PetscScalar> *c,
                                               bool *fitted) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
  int ok = FitLocal(delta.data(), c) ? 1 : 0;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, tg_.comm));
  *fitted = ok == 1;
  PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::LinearSlip(KSP ksp, double *smax) {
  PetscFunctionBeginUser;
  *smax = INFINITY;
  Vec x;
  PetscCall(KSPBuildSolution(ksp, nullptr, &x));
  const PetscInt m = 2 * Points();
  const PetscScalar *xa, *ba;
  std::vector<double> c;
  PetscCall(VecGetArrayRead(x, &xa));
  const bool ok = FitLocal(xa, &c);
  PetscCall(VecRestoreArrayRead(x, &xa));
  if (!ok) PetscFunctionReturn(PETSC_SUCCESS);
  std::vector<double> r(m);
  PetscCall(VecGetArrayRead(kb_, &ba));
  for (PetscInt i = 0; i < m; ++i) r[i] = ba[i];
  PetscCall(VecRestoreArrayRead(kb_, &ba));
  for (size_t j = 0; j < kused_; ++j)
    for (PetscInt i = 0; i < m; ++i) r[i] -= c[j] * kaz_[j][i];
  double s = 0;
  for (PetscInt k = 0; k < Points(); ++k) s = std::fmax(s, std::hypot(r[2 * k], r[2 * k + 1]));
  *smax = s;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::Setup(const CouplingTargets &targets) {
  PetscFunctionBeginUser;
  tg_ = targets;
  PetscCheck(tg_.grid && tg_.fluid && tg_.grid->no_slip_bottom, tg_.comm, PETSC_ERR_ORDER,
             "the constraint coupling needs the flow on a grid with the no-slip bottom wall");
  PetscCheck(!tg_.flaps || tg_.drive->fluid, tg_.comm, kErrInput,
             "-flap_coupling false needs -wall_treatment immersed (with the wall as the boundary the flaps are "
             "always coupled)");
  PetscCall(options.SetFromOptions(tg_.comm));
  PetscCall(tg_.fluid->SeparateForcePressure());
  PetscCall(transfer_.Create(*tg_.grid, tg_.kernel));
  PetscCall(spread_.Create(*tg_.grid, tg_.kernel));
  second_order_ = tg_.flaps && !tg_.flaps->flaps.empty() && tg_.flaps->flaps[0].time_order == 2;
  nb_ = tg_.wall ? tg_.wall->Points() : 0;
  ds_.clear();
  if (tg_.wall) ds_ = tg_.wall->ds;
  flap_offset_.clear();
  if (tg_.flaps) {
    tg_.flaps->consistent = true;  // the step a function of the forces, LinearResponse its derivative
    for (const Filament &f : tg_.flaps->flaps) {
      flap_offset_.push_back((PetscInt)ds_.size());
      const std::vector<double> w = f.Weights();
      ds_.insert(ds_.end(), w.begin() + 1, w.end());
      // A point below the wall cannot be held by it: an input error, named.
      for (PetscInt k = 0; k < f.Points(); ++k)
        PetscCheck(f.X[2 * k + 1] >= -1e-12, tg_.comm, kErrInput,
                   "point %d of flap '%s' at (%g, %g) lies below the wall (y < 0 in the wall's frame): check the "
                   "flap's angle and clamp (-flap_angle_deg, -flap_gap)",
                   (int)k, f.name.c_str(), f.X[2 * k], f.X[2 * k + 1]);
    }
  }
  const PetscInt n = Points();
  lambda_.assign(2 * n, 0.0);
  U_.assign(2 * n, 0.0);
  V_.assign(2 * n, 0.0);
  R_.assign(2 * n, 0.0);
  wall_force_.assign(2 * nb_, 0.0);
  PetscCall(DMCreateGlobalVector(tg_.grid->da, &fx_));
  PetscCall(VecDuplicate(fx_, &fy_));
  PetscCall(SetPoints());
  if (n > 0) {
    // The Lagrangian system is replicated: every rank runs the same GMRES on
    // its own copy, the products' Poisson solves and interpolations being the
    // collective parts; ConvergedAll keeps the ranks' decisions identical.
    PetscCall(MatCreateShell(PETSC_COMM_SELF, 2 * n, 2 * n, 2 * n, 2 * n, this, &A_));
    PetscCall(MatShellSetOperation(A_, MATOP_MULT, (void (*)(void))MultShell));
    PetscCall(VecCreateSeq(PETSC_COMM_SELF, 2 * n, &kx_));
    PetscCall(VecDuplicate(kx_, &kb_));
    PetscCall(KSPCreate(PETSC_COMM_SELF, &ksp_));
    PetscCall(KSPSetOptionsPrefix(ksp_, "constraint_"));
    PetscCall(KSPSetOperators(ksp_, A_, A_));
    PetscCall(KSPSetType(ksp_, KSPGMRES));
    PetscCall(KSPSetPCSide(ksp_, PC_RIGHT));
    PetscCall(KSPSetNormType(ksp_, KSP_NORM_UNPRECONDITIONED));
    // The 2-norm over all points bounds the largest point's slip. The
    // absolute tolerance is set before each solve (AfterPredictor), from
    // -constraint_tol; -constraint_ksp_max_it and _rtol are the user's.
    PetscCall(KSPSetTolerances(ksp_, 1e-12, 0.8 * options.tol, 1e10, 100));
    PC pc;
    PetscCall(KSPGetPC(ksp_, &pc));
    PetscCall(PCSetType(pc, PCSHELL));
    PetscCall(PCShellSetContext(pc, this));
    PetscCall(PCShellSetApply(pc, ApplyPC));
    PetscCall(PCShellSetName(pc, "block diagonal: buckle J P S (exact), flaps J S - dV/dlambda"));
    PetscCall(KSPConvergedDefaultCreate(&converged_ctx_));
    PetscCall(KSPSetConvergenceTest(ksp_, ConvergedAll, this, nullptr));
    PetscCall(KSPSetFromOptions(ksp_));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::SetPoints() {
  PetscFunctionBeginUser;
  std::vector<PointGroup> groups;
  xy_.clear();
  if (tg_.wall) {
    tg_.wall->Positions(0.0, &xy_);  // at rest in the wall's frame
    groups.push_back({"buckle", 0, nb_});
  }
  std::vector<double> xs(xy_);  // the points of S
  if (tg_.flaps) {
    for (size_t i = 0; i < tg_.flaps->flaps.size(); ++i) {
      const Filament &f = tg_.flaps->flaps[i];
      // First order: J and S at X^n. Second order: the velocity is matched at
      // t^{n+1} and the force acts over the step, at its centre, so J at
      // X^n + r (X^n - X^{n-1}) and S at X^n + (r / 2) (X^n - X^{n-1}),
      // r = h / h_old, extrapolated from the flaps' last two levels (errors
      // O(h^2)); no point below the wall (y >= 0).
      const double r = (second_order_ && h_ > 0 && f.steps > 0 && f.LastStep() > 0) ? h_ / f.LastStep() : 0.0;
      for (PetscInt k = 1; k < f.Points(); ++k)
        for (int d = 0; d < 2; ++d) {
          const double x = f.X[2 * k + d], dx = x - f.X_old[2 * k + d];
          xy_.push_back(d == 1 ? std::fmax(x + r * dx, 0.0) : x + r * dx);
          xs.push_back(d == 1 ? std::fmax(x + 0.5 * r * dx, 0.0) : x + 0.5 * r * dx);
        }
      groups.push_back({"flap " + f.name + " (from node 1)", flap_offset_[i], f.Points() - 1});
    }
  }
  PetscCall(transfer_.SetPoints(xy_, groups));
  PetscCall(spread_.SetPoints(xs, groups));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::ExactBlock(PetscInt offset, PetscInt count, Eigen::MatrixXd *A) {
  PetscFunctionBeginUser;
  const PetscInt m = 2 * count;
  PetscCall(PetscLogEventBegin(Events().constraint_fields, 0, 0, 0, 0));
  A->resize(m, m);
  std::vector<double> e(m, 0.0), col;
  for (PetscInt j = 0; j < m; ++j) {
    PetscCall(VecSet(fx_, 0.0));
    PetscCall(VecSet(fy_, 0.0));
    e[j] = 1.0;
    PetscCall(spread_.Spread(offset, count, e.data(), ds_.data() + offset, fx_, fy_, 1.0));
    e[j] = 0.0;
    PetscCall(tg_.fluid->ProjectField(fx_, fy_));
    PetscCall(transfer_.InterpolateRange(fx_, fy_, offset, count, &col));
    for (PetscInt i = 0; i < m; ++i) (*A)(i, j) = col[i];
  }
  PetscCall(PetscLogEventEnd(Events().constraint_fields, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::AssembleBucklePC() {
  PetscFunctionBeginUser;
  PetscCall(ExactBlock(0, nb_, &buckle_block_));
  buckle_pc_h_ = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::FitProjectionFactors() {
  PetscFunctionBeginUser;
  const PetscInt n = Points(), nf = n - nb_;
  proj_factor_ = {1.0, 1.0};
  if (nf == 0) PetscFunctionReturn(PETSC_SUCCESS);
  Eigen::MatrixXd A;
  PetscCall(ExactBlock(nb_, nf, &A));  // the flaps' exact block J_f P S_f
  // Its least-squares multiple of the Gram block J_f S_f, per component: the
  // Frobenius projection sum A_kl G_kl / sum G_kl^2 over the Gram's entries.
  std::vector<GramEntry> entries;
  for (int c = 0; c < 2; ++c) {
    double num = 0, den = 0;
    entries.clear();
    transfer_.AppendGram(spread_, c, 0, 0, &entries);
    for (const GramEntry &g : entries)
      if (g.row >= nb_ && g.col >= nb_) {
        const double gv = g.value * ds_[g.col];
        num += A(2 * (g.row - nb_) + c, 2 * (g.col - nb_) + c) * gv;
        den += gv * gv;
      }
    // (No Gram entries, e.g. every point on the wall: the Gram block as it is.)
    proj_factor_[c] = (den > 0 && num > 0 && std::isfinite(num / den)) ? num / den : 1.0;
  }
  PetscCall(PetscInfo(nullptr, "constraint: the flaps' projection factors %g (u), %g (v)\n", proj_factor_[0],
                      proj_factor_[1]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::FlapResponse(const double *x, std::vector<double> *dV) {
  PetscFunctionBeginUser;
  const Eigen::Index m = 2 * (Eigen::Index)Points();
  Eigen::MatrixXd out;
  PetscCall(FlapResponse(Eigen::Map<const Eigen::MatrixXd>(x, m, 1), &out));
  dV->assign(out.data(), out.data() + m);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::FlapResponse(const Eigen::MatrixXd &X, Eigen::MatrixXd *dV) {
  PetscFunctionBeginUser;
  FilamentSystem &fs = *tg_.flaps;
  const double scale = -(1.0 + flap_beta_) / tg_.drive->eps;  // the flaps' force of StepFlaps(), per unit lambda
  const Eigen::Index K = X.cols();
  // The flaps' rows (2 n each, node 0 the clamp: no unknown) from the points'.
  Eigen::Index rows = 0;
  for (const Filament &f : fs.flaps) rows += 2 * f.Points();
  Eigen::MatrixXd da = Eigen::MatrixXd::Zero(rows, K), dv;
  Eigen::Index r0 = 0;
  for (size_t i = 0; i < fs.flaps.size(); ++i) {
    const PetscInt np = fs.flaps[i].Points(), o = flap_offset_[i];
    da.middleRows(r0 + 2, 2 * (np - 1)) = scale * X.middleRows(2 * o, 2 * (np - 1));
    r0 += 2 * np;
  }
  PetscCall(fs.LinearResponse(da, &dv));
  dV->setZero(X.rows(), K);
  r0 = 0;
  for (size_t i = 0; i < fs.flaps.size(); ++i) {
    const PetscInt np = fs.flaps[i].Points(), o = flap_offset_[i];
    dV->middleRows(2 * o, 2 * (np - 1)) = dv.middleRows(r0 + 2, 2 * (np - 1));
    r0 += 2 * np;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::AssembleFlapPC() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
  const PetscInt n = Points(), nf = n - nb_, m = 2 * nf;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
  std::vector<GramEntry> entries;
  for (int c = 0; c < 2; ++c) {
    entries.clear();
    transfer_.AppendGram(spread_, c, 0, 0, &entries);
    for (const GramEntry &e : entries)
      if (e.row >= nb_ && e.col >= nb_)
        M(2 * (e.row - nb_) + c, 2 * (e.col - nb_) + c) += proj_factor_[c] * h_ * e.value * ds_[e.col];
  }
  // The flaps' response to each of their unknowns, all at once.
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(2 * n, m), dV;
  X.bottomRows(m).setIdentity();
  PetscCall(FlapResponse(X, &dV));
  M -= dV.bottomRows(m);
  flap_lu_.compute(M);
  flap_block_ = M;
  flap_pc_age_ = 0;
  flap_pc_spring_ = tg_.flaps->spring.active;
  PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::MultShell(Mat A, Vec x, Vec y) {
  PetscFunctionBeginUser;
  ConstraintCoupling *self;
  PetscCall(MatShellGetContext(A, &self));
  const PetscScalar *xa;
  PetscScalar *ya;
  PetscCall(VecGetArrayRead(x, &xa));
  PetscCall(VecGetArray(y, &ya));
  PetscCall(self->Mult(xa, ya));
  PetscCall(VecRestoreArrayRead(x, &xa));
  PetscCall(VecRestoreArray(y, &ya));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::ProjectForces(const double *x) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().constraint_fields, 0, 0, 0, 0));
  PetscCall(VecSet(fx_, 0.0));
  PetscCall(VecSet(fy_, 0.0));
  PetscCall(spread_.Spread(0, Points(), x, ds_.data(), fx_, fy_, h_));
  PetscInt j0, j1;
  spread_.Rows(0, Points(), &j0, &j1);  // the spread field's rows
  PetscCall(tg_.fluid->ProjectField(fx_, fy_, j0, j1));
  PetscCall(PetscLogEventEnd(Events().constraint_fields, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::Mult(const double *x, double *y) {
  PetscFunctionBeginUser;
  const PetscInt n = Points();
  // The whole product's field work (ProjectForces' own event nests: counted once).
  PetscCall(PetscLogEventBegin(Events().constraint_fields, 0, 0, 0, 0));
  PetscCall(ProjectForces(x));
  PetscCall(RecordProduct(x));  // the field h P S x now in kwu_, kwv_ [kused_ - 1]
  std::vector<double> Jx;
  PetscCall(transfer_.Interpolate(kwu_[kused_ - 1], kwv_[kused_ - 1], &Jx));
  PetscCall(PetscLogEventEnd(Events().constraint_fields, 0, 0, 0, 0));
  for (PetscInt m = 0; m < 2 * n; ++m) y[m] = Jx[m];
  if (tg_.flaps) {
    std::vector<double> dV;
    PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
    PetscCall(FlapResponse(x, &dV));
    PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
    for (PetscInt m = 2 * nb_; m < 2 * n; ++m) y[m] -= dV[m];
  }
  kaz_[kused_ - 1].assign(y, y + 2 * n);
  kjx_[kused_ - 1] = std::move(Jx);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::ApplyPC(PC pc, Vec x, Vec y) {
  PetscFunctionBeginUser;
  ConstraintCoupling *self;
  PetscCall(PCShellGetContext(pc, &self));
  const PetscInt mb = 2 * self->nb_, m = 2 * self->Points();
  PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
  const PetscScalar *xa;
  PetscScalar *ya;
  PetscCall(VecGetArrayRead(x, &xa));
  PetscCall(VecGetArray(y, &ya));
  Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(xa, m), c;
  const bool rec = self->rw_.cols() > 0;
  if (rec) {
    c = self->rg_.solve(self->rw_.transpose() * r);
    r -= self->rw_ * c;
  }
  if (mb > 0) {
    Eigen::Map<Eigen::VectorXd>(ya, mb) = self->buckle_lu_.solve(r.head(mb));
  }
  if (m > mb) {
    Eigen::Map<Eigen::VectorXd>(ya + mb, m - mb) = self->flap_lu_.solve(r.tail(m - mb));
  }
  if (rec) Eigen::Map<Eigen::VectorXd>(ya, m) += self->rzm_ * c;
  PetscCall(VecRestoreArrayRead(x, &xa));
  PetscCall(VecRestoreArray(y, &ya));
  PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The preconditioner with the kept products of the last steps (the newest
// -constraint_recycle, since the last change of the step size): z_j and w_j =
// A z_j, a residual r is split into the part W c fitted by the w_j (least
// squares, regularised: c = (W^T W + mu^2 I)^{-1} W^T r), mapped to Z c
// (A^{-1} on that span, for the operator of the steps they came from), and the
// rest, mapped by the block diagonal B:
//     M^{-1} r = Z c + B^{-1} (r - W c).
// The operator changes little from step to step (the points move by a few
// hundredths of a cell), so the directions GMRES needed in the last steps,
// because B misses the projection's coupling between the points, are nearly
// inverted. No Poisson solve; the kept directions are part of the
// preconditioner only (the products of the step are GMRES's own). The
// preconditioner then depends on the run's history: the solution agrees
// between rank counts (and with a round-off twin) to the solve's tolerance,
// not to round-off (-constraint_recycle 0 restores that; docs/NUMERICS.md).
PetscErrorCode ConstraintCoupling::BuildRecycled() {
  PetscFunctionBeginUser;
  const Eigen::Index m = 2 * (Eigen::Index)Points(), k = (Eigen::Index)rjx_.size();
  rw_.resize(m, 0);
  rzm_.resize(m, 0);
  if (k == 0) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
  // w_j = h J P S z_j (kept: the points have moved by a few hundredths of a
  // cell since) - dV/dlambda z_j (the flaps' response, recomputed at their
  // current linearisation: it changes fast, by the tension and the spring).
  Eigen::MatrixXd W(m, k), Z(m, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    W.col(j) = Eigen::Map<const Eigen::VectorXd>(rjx_[j].data(), m);
    Z.col(j) = Eigen::Map<const Eigen::VectorXd>(rz_[j].data(), m);
  }
  if (tg_.flaps) {
    Eigen::MatrixXd dV;
    PetscCall(FlapResponse(Z, &dV));  // all k at once
    W.bottomRows(m - 2 * nb_) -= dV.bottomRows(m - 2 * nb_);
  }
  // The least-squares fit of a residual by the w_j, regularised (mu^2 =
  // kRecycledReg^2 max_j |w_j|^2 added to W^T W): continuous in the kept
  // products, so that round-off in them (their directions are those of small
  // residuals, known to about 1e-11 relative) is not amplified by nearly
  // dependent directions, and no discrete choice (a rank decision) makes 1 and
  // 2 ranks part.
  Eigen::MatrixXd G = W.transpose() * W;
  const double mu2 = kRecycledReg * kRecycledReg * G.diagonal().maxCoeff();
  G.diagonal().array() += mu2;
  rg_.compute(G);
  rw_ = std::move(W);
  rzm_ = std::move(Z);
  PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void ConstraintCoupling::KeepRecycled() {
  // The newest first: this GMRES solve's products, then the older ones, up to -constraint_recycle.
  std::vector<std::vector<double>> z, jx;
  for (size_t j = kused_; j-- > 0 && (PetscInt)z.size() < options.recycle;) {
    z.push_back(kz_[j]);
    jx.push_back(kjx_[j]);
  }
  for (size_t j = 0; j < rz_.size() && (PetscInt)z.size() < options.recycle; ++j) {
    z.push_back(rz_[j]);
    jx.push_back(rjx_[j]);
  }
  rz_.swap(z);
  rjx_.swap(jx);
}

PetscErrorCode ConstraintCoupling::ConvergedAll(KSP ksp, PetscInt it, PetscReal rnorm, KSPConvergedReason *reason,
                                                void *ctx) {
  PetscFunctionBeginUser;
  ConstraintCoupling *self = static_cast<ConstraintCoupling *>(ctx);
  PetscCall(KSPConvergedDefault(ksp, it, rnorm, reason, self->converged_ctx_));
  // Before the 2-norm gets there, the largest point's linearised slip may:
  // the true residual b - sum c_k A z_k of the current iterate, from the
  // products kept, at no further Poisson solve. It cannot lie below
  // |r|_2 / sqrt(points).
  const double target = self->gmres_target_;
  if (*reason == KSP_CONVERGED_ITERATING && it > 0 && rnorm <= target * std::sqrt((double)self->Points())) {
    double smax;
    // The constraint's algebra; KSPBuildSolution applies the preconditioner,
    // logged under the same event (PETSc counts a nested event once).
    PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
    PetscCall(self->LinearSlip(ksp, &smax));
    PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
    if (smax <= target) *reason = KSP_CONVERGED_ATOL;
  }
  // Every rank continues while one does; any divergence stops them all.
  int mine[2] = {(int)*reason, -(int)*reason}, all[2];
  PetscCallMPI(MPI_Allreduce(mine, all, 2, MPI_INT, MPI_MIN, self->tg_.comm));
  if (all[0] < 0) *reason = (KSPConvergedReason)all[0];
  else if (all[0] == 0) *reason = KSP_CONVERGED_ITERATING;
  else *reason = (KSPConvergedReason)(-all[1]);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::StepFlaps(double t, double h, bool *diverged) {
  PetscFunctionBeginUser;
  if (!tg_.flaps) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscLogEventBegin(Events().flap_solve, 0, 0, 0, 0));
  FilamentSystem &fs = *tg_.flaps;
  const FlapDrive &drive = *tg_.drive;
  // The frame's inertial force on the flaps' excess line density (their unit
  // mass): -dU_w/dt e_x at the time of the step's second difference: t^n for
  // the three-level formula (centred), t^{n+1} for the four-level one.
  const double tf = second_order_ ? t + h : t;
  const double frame = (tg_.wall && tg_.wall->InWallFrame()) ? -tg_.wall->Acceleration(tf) : 0.0;
  std::vector<Eigen::Vector2d> bases;
  std::vector<std::vector<double>> accel;
  for (size_t i = 0; i < fs.flaps.size(); ++i) {
    Filament &f = fs.flaps[i];
    const PetscInt np = f.Points(), o = flap_offset_[i];
    std::vector<double> a(2 * np);
    f.F[0] = f.F[1] = 0.0;
    for (PetscInt k = 1; k < np; ++k)
      for (int d = 0; d < 2; ++d) f.F[2 * k + d] = FlapForce(2 * (o + k - 1) + d) / drive.eps;
    for (PetscInt k = 0; k < np; ++k) {
      a[2 * k] = frame + drive.gravity[0] - f.F[2 * k];
      a[2 * k + 1] = drive.gravity[1] - f.F[2 * k + 1];
    }
    accel.push_back(a);
    bases.push_back(f.Node(f.X, 0));  // the clamp, at rest in the wall's frame
  }
  PetscCall(fs.Step(tg_.comm, h, bases, accel, drive.damping, {}, false, diverged));
  if (diverged) {  // every rank's verdict the same (the flaps are replicated; this makes sure)
    int bad = *diverged ? 1 : 0;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, tg_.comm));
    *diverged = bad != 0;
  }
  if (diverged && *diverged) {
    PetscCall(PetscLogEventEnd(Events().flap_solve, 0, 0, 0, 0));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  for (size_t i = 0; i < fs.flaps.size(); ++i) {
    const std::vector<double> v = fs.flaps[i].TrialVelocity(h);
    const PetscInt np = fs.flaps[i].Points(), o = flap_offset_[i];
    for (PetscInt k = 1; k < np; ++k)
      for (int d = 0; d < 2; ++d) V_[2 * (o + k - 1) + d] = v[2 * k + d];
  }
  PetscCall(PetscLogEventEnd(Events().flap_solve, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::Residual(double *rmax) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().constraint_fields, 0, 0, 0, 0));
  PetscCall(transfer_.Interpolate(tg_.fluid->u, tg_.fluid->v, &U_));
  double r = 0;
  for (PetscInt k = 0; k < Points(); ++k) {
    R_[2 * k] = U_[2 * k] - V_[2 * k];
    R_[2 * k + 1] = U_[2 * k + 1] - V_[2 * k + 1];
    r = std::fmax(r, std::hypot(R_[2 * k], R_[2 * k + 1]));
  }
  PetscCallMPI(MPI_Allreduce(&r, rmax, 1, MPI_DOUBLE, MPI_MAX, tg_.comm));
  PetscCall(PetscLogEventEnd(Events().constraint_fields, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::BeforePredictor(double, double) { return PETSC_SUCCESS; }

PetscErrorCode ConstraintCoupling::AfterPredictor(double t, double h) {
  PetscFunctionBeginUser;
  FluidSolver &fluid = *tg_.fluid;
  const PetscInt n = Points();
  h_ = h;
  PetscCall(PetscLogEventBegin(Events().constraint, 0, 0, 0, 0));
  PetscCall(SetPoints());  // the flaps at X^n
  PetscCall(PetscLogEventEnd(Events().constraint, 0, 0, 0, 0));
  // The buckle's block and the flaps' projection factors (one Poisson solve
  // per unknown each), at the first step: a run that only sets up
  // (-max_steps 0) does not pay for them. Their solves are not counted in the
  // step's.
  if (nb_ > 0 && buckle_block_.rows() != 2 * nb_) PetscCall(AssembleBucklePC());
  if (tg_.flaps && proj_factor_[0] == 0) PetscCall(FitProjectionFactors());
  const PetscInt solves0 = fluid.pressure.solves + fluid.pressure.exact_solves;
  if (nb_ > 0 && h != buckle_pc_h_) {
    const double shift = 1e-10 * buckle_block_.diagonal().cwiseAbs().maxCoeff();
    buckle_lu_.compute(h * buckle_block_ + shift * Eigen::MatrixXd::Identity(2 * nb_, 2 * nb_));
    buckle_pc_h_ = h;
  }
  // The initial guess: lambda^n + theta (h / h_prev) (lambda^n - lambda^{n-1}).
  // theta = 1 (the linear extrapolation) lets roundoff grow in the modes the
  // solve leaves below its tolerance: 1 and 2 ranks then differed by 1e-9
  // after 300 steps (0.9: 5e-9 after 400); 0.5 keeps them within 1e-12 and
  // saves 14 % of the Poisson solves (docs/NUMERICS.md).
  {
    const std::vector<double> current = lambda_;
    // The flaps' force at t^{n+1} (second order): the fluid's lambda acts over
    // the step (at t^{n+1/2}), extrapolated with the previous step's
    // (t^{n-1/2}): lambda + h / (h + h_prev) (lambda - lambda^n). Not on the
    // first step from rest (no previous force).
    flap_beta_ = (second_order_ && h_prev_ > 0) ? h / (h + h_prev_) : 0.0;
    if (lambda_prev_.size() == lambda_.size() && h_prev_ > 0) {
      const double r = kExtrapolation * h / h_prev_;
      for (PetscInt m = 0; m < 2 * n; ++m) lambda_[m] += r * (lambda_[m] - lambda_prev_[m]);
    }
    lambda_prev_ = current;
    h_prev_ = h;
  }
  // u^{n+1} = P (u* + h S lambda) with the guess. Where the pressure KSP is
  // iterative, P u* + P (h S lambda): the flow's part by the KSP (warm-started
  // from its own history), the forces' by an exact solve
  // (FluidSolver::SeparateForcePressure); u* takes the forces as well, for a
  // Reproject().
  if (fluid.SeparatesForcePressure()) {
    PetscCall(fluid.Project(h));
    PetscCall(ProjectForces(lambda_.data()));  // (fx_, fy_) = P h S lambda; u* += h S lambda below
    PetscCall(spread_.Spread(0, n, lambda_.data(), ds_.data(), fluid.u_star, fluid.v_star, h));
    const PetscScalar one = 1.0;
    const Vec phi = fluid.FieldPotential();
    PetscCall(fluid.AddProjected(1, &one, &fx_, &fy_, &phi, h));
  } else {
    PetscCall(spread_.Spread(0, n, lambda_.data(), ds_.data(), fluid.u_star, fluid.v_star, h));
    PetscCall(fluid.Project(h));
  }
  {
    bool diverged = false;
    PetscCall(StepFlaps(t, h, &diverged));
    if (diverged) {
      PetscCall(Fail(tg_.comm, Format("the constraint solve failed at t = %g (step size %g): the flaps' step "
                                      "diverged under the initial guess; reduce -dt",
                                      t + h, h)));
      PetscFunctionReturn(PETSC_SUCCESS);
    }
  }
  double rmax;
  PetscCall(Residual(&rmax));
  PetscInt newton = 0, ksp_its = 0;
  std::vector<double> delta(2 * n);
  while (rmax > options.tol) {
    if (newton >= options.newton_max) {
      PetscCall(Fail(tg_.comm, Format("the constraint solve did not converge at t = %g (step size %g): largest "
                                      "slip %g after %d Newton iterations (%d GMRES iterations) exceeds "
                                      "-constraint_tol %g; reduce -dt or raise -constraint_newton_max",
                                      t + h, h, rmax, (int)newton, (int)ksp_its, options.tol)));
      PetscFunctionReturn(PETSC_SUCCESS);
    }
    // The kept products' flow part is another operator's where the step
    // size changed: forgotten.
    if (recycled_h_ != h) {
      rz_.clear();
      rjx_.clear();
      recycled_h_ = h;
    }
    if (tg_.flaps && (flap_pc_age_ < 0 || flap_pc_age_ >= options.pc_interval ||
                      flap_pc_spring_ != tg_.flaps->spring.active))
      PetscCall(AssembleFlapPC());
    PetscScalar *b;
    PetscCall(VecGetArray(kb_, &b));
    for (PetscInt m = 0; m < 2 * n; ++m) b[m] = -R_[m];
    PetscCall(VecRestoreArray(kb_, &b));
    PetscCall(VecSet(kx_, 0.0));
    if (newton > 0) KeepRecycled();  // the previous Newton iteration's products
    PetscCall(BuildRecycled());
    kused_ = 0;
    // GMRES's target: 0.8 -constraint_tol, the rest left to the flaps'
    // nonlinearity (the linearised response's error, factor rho; small since
    // the response is the consistent step's exact derivative: with 0.5 the
    // production case at dt 5.2e-4 took 4.31 GMRES iterations per step, with
    // 0.8 3.75, Newton's iterations 1.03 in both). Where one
    // Newton iteration does not get there, a fixed target would stall Newton
    // at 0.8 tol / (1 - rho) > tol when rho > 1/5 (measured with 0.5: tensions of
    // thousands on the grid 2.25 times finer, 20 iterations at 1.09e-5):
    // each further iteration asks GMRES for 5 times less.
    gmres_target_ = 0.8 * options.tol * std::pow(0.2, (double)std::min<PetscInt>(newton, 6));
    {
      PetscReal rtol, atol, dtol;
      PetscInt maxit;
      PetscCall(KSPGetTolerances(ksp_, &rtol, &atol, &dtol, &maxit));
      PetscCall(KSPSetTolerances(ksp_, rtol, gmres_target_, dtol, maxit));
    }
    PetscCall(KSPSolve(ksp_, kb_, kx_));
    KSPConvergedReason reason;
    PetscInt its;
    PetscCall(KSPGetConvergedReason(ksp_, &reason));
    PetscCall(KSPGetIterationNumber(ksp_, &its));
    ksp_its += its;
    if (reason <= 0) {
      PetscCall(Fail(tg_.comm, Format("the constraint solve did not converge at t = %g (step size %g): GMRES "
                                      "stopped with %s after %d iterations (largest slip %g); raise "
                                      "-constraint_ksp_max_it or reduce -dt",
                                      t + h, h, KSPConvergedReasons[reason], (int)its, rmax)));
      PetscFunctionReturn(PETSC_SUCCESS);
    }
    const PetscScalar *xa;
    PetscCall(VecGetArrayRead(kx_, &xa));
    for (PetscInt m = 0; m < 2 * n; ++m) delta[m] = xa[m];
    PetscCall(VecRestoreArrayRead(kx_, &xa));
    std::vector<PetscScalar> coef;
    bool fitted;
    PetscCall(FitProducts(delta, &coef, &fitted));
    // Backtracking: where the linearised flaps' response is far off (large
    // tensions, an impulsive start), a full Newton step can ask the flaps'
    // inextensibility projection for more than it can take, or raise the
    // slip: halve it until their step converges and (where the flow's update
    // is the kept products' sum, linear in the fraction and free of Poisson
    // solves) the largest slip falls. Measured: on the grid 2.25 times finer
    // at a tip-spring force of 3500 a full step took the slip from 1e-5 to 3.1.
    const std::vector<double> lambda0 = lambda_;
    const double rmax0 = rmax;
    double alpha = 1, applied = 0;  // the fraction tried, and the one the flow holds
    std::vector<PetscScalar> dc(coef.size());
    for (int cut = 0;; ++cut) {
      for (PetscInt m = 0; m < 2 * n; ++m) lambda_[m] = lambda0[m] + alpha * delta[m];
      bool diverged = false;
      PetscCall(StepFlaps(t, h, &diverged));
      const bool bad = diverged;
      if (!bad && !fitted) break;  // the flow's update is a Poisson solve: taken once, below
      if (!bad) {
        for (size_t k = 0; k < coef.size(); ++k) dc[k] = (alpha - applied) * coef[k];
        PetscCall(fluid.AddProjected((PetscInt)kused_, dc.data(), kwu_.data(), kwv_.data(), kphi_.data(), h));
        applied = alpha;
        PetscCall(Residual(&rmax));
        if (rmax < rmax0 || cut >= 10) break;  // after 10 halvings: the smallest step, Newton goes on
      }
      if (cut >= 10) {
        PetscCall(Fail(tg_.comm, Format("the constraint solve did not converge at t = %g (step size %g): the "
                                        "flaps' step diverged for every fraction of the Newton step down to 2^-10 "
                                        "(largest slip %g); reduce -dt",
                                        t + h, h, rmax0)));
        PetscFunctionReturn(PETSC_SUCCESS);
      }
      alpha *= 0.5;
      ++backtracks_;
    }
    for (PetscInt m = 0; m < 2 * n; ++m) delta[m] *= alpha;
    PetscCall(spread_.Spread(0, n, delta.data(), ds_.data(), fluid.u_star, fluid.v_star, h));
    if (!fitted) {
      PetscCall(fluid.Reproject(h));
      ++reprojects_;
      PetscCall(Residual(&rmax));
    }
    ++newton;
    double lmax = 0, dmax = 0;
    for (PetscInt m = 2 * nb_; m < 2 * n; ++m) {
      lmax = std::fmax(lmax, std::fabs(lambda_[m]));
      dmax = std::fmax(dmax, std::fabs(delta[m]));
    }
    PetscCall(PetscInfo(nullptr,
                        "constraint: step %lld Newton %d: GMRES %d (%s), largest slip %g; flaps' largest force %g, "
                        "its change %g\n",
                        steps_ + 1, (int)newton, (int)its, KSPConvergedReasons[reason], rmax, lmax, dmax));
  }
  if (newton > 0) KeepRecycled();
  if (tg_.flaps) {
    tg_.flaps->Commit(h);
    if (flap_pc_age_ >= 0) ++flap_pc_age_;
  }
  slip_max_ = rmax;
  slip_max_run_ = std::fmax(slip_max_run_, rmax);
  newton_last_ = newton;
  ksp_last_ = ksp_its;
  solves_last_ = fluid.pressure.solves + fluid.pressure.exact_solves - solves0;
  newton_total_ += newton;
  ksp_total_ += ksp_its;
  solves_total_ += solves_last_;
  ksp_max_step_ = std::max(ksp_max_step_, ksp_its);
  newton_max_step_ = std::max(newton_max_step_, newton);
  ++steps_;
  PetscCall(UpdateSlipReports());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::UpdateSlipReports() {
  PetscFunctionBeginUser;
  for (PetscInt m = 0; m < 2 * nb_; ++m) wall_force_[m] = lambda_[m];
  buckle_slip_ = 0;
  for (PetscInt k = 0; k < nb_; ++k) buckle_slip_ = std::fmax(buckle_slip_, std::hypot(R_[2 * k], R_[2 * k + 1]));
  flap_slip_ = SlipReport();
  momentum_error_ = 0;
  if (!tg_.flaps) PetscFunctionReturn(PETSC_SUCCESS);
  // The flaps' force on the fluid, sum lambda ds (extrapolated to t^{n+1} at
  // second order: FlapForce()), against eps times the force their step took,
  // sum F ds: the same force. At first order momentum is then exchanged
  // exactly in each step; at second order the flaps' impulses over a run add
  // up to the fluid's but for h (lambda^N - lambda^0) / 2 (docs/NUMERICS.md).
  Eigen::Vector2d on_fluid(0, 0), on_flaps(0, 0);
  SlipStats stats;
  for (size_t i = 0; i < tg_.flaps->flaps.size(); ++i) {
    Filament &f = tg_.flaps->flaps[i];
    const PetscInt np = f.Points(), o = flap_offset_[i];
    const std::vector<double> w = f.Weights();
    f.U_ib.assign(2 * np, 0.0);  // the clamp: the wall's velocity, 0
    for (PetscInt k = 1; k < np; ++k) {
      for (int d = 0; d < 2; ++d) {
        f.U_ib[2 * k + d] = U_[2 * (o + k - 1) + d];
        on_fluid[d] += FlapForce(2 * (o + k - 1) + d) * ds_[o + k - 1];
        on_flaps[d] += tg_.drive->eps * f.F[2 * k + d] * w[k];
      }
    }
    stats.Add(f.U_ib.data(), f.V, w);
  }
  flap_slip_.max = stats.max;
  flap_slip_.rms = stats.Rms();
  flap_slip_.tip = stats.tip;
  flap_slip_.body = stats.max_body;
  flap_slip_.s = stats.max_s;
  const double scale = std::fmax(on_fluid.norm(), 1e-300);
  momentum_error_ = (on_fluid - on_flaps).norm() / scale;
  momentum_error_max_ = std::fmax(momentum_error_max_, momentum_error_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> ConstraintCoupling::Columns() const {
  return {"constraint_slip", "constraint_newton", "constraint_gmres", "constraint_poisson_solves", "momentum_error"};
}

void ConstraintCoupling::ColumnValues(std::vector<double> *v) const {
  v->insert(v->end(), {slip_max_, (double)newton_last_, (double)ksp_last_, (double)solves_last_, momentum_error_});
}

void ConstraintCoupling::AddSummary(JsonObject *wall, JsonObject *flaps) const {
  JsonObject o;
  o.Add("tol", options.tol).Add("newton_max", (long long)options.newton_max);
  o.Add("pc_interval", (long long)options.pc_interval);
  if (proj_factor_[0] != 0) o.Add("projection_factor_u", proj_factor_[0]).Add("projection_factor_v", proj_factor_[1]);
  o.Add("buckle_points", (long long)nb_).Add("points", (long long)Points());
  o.Add("slip_max", slip_max_run_).Add("momentum_error_max", momentum_error_max_);
  const double ns = steps_ > 0 ? (double)steps_ : 1.0;
  o.Add("steps", (long long)steps_);
  o.Add("newton_per_step", newton_total_ / ns).Add("gmres_per_step", ksp_total_ / ns);
  o.Add("poisson_solves_per_step", solves_total_ / ns);
  o.Add("newton_backtracks", backtracks_).Add("newton_reprojects", reprojects_);
  o.Add("gmres_max_step", (long long)ksp_max_step_).Add("newton_max_step", (long long)newton_max_step_);
  if (flaps) flaps->Add("constraint", o);
  else if (wall) wall->Add("constraint", o);
}

void ConstraintCoupling::SaveState(StateBag *bag) const {
  bag->Put("constraint.lambda", lambda_);
  if (!lambda_prev_.empty()) {
    bag->Put("constraint.lambda_prev", lambda_prev_);
    bag->Put("constraint.h_prev", h_prev_);
  }
  if (proj_factor_[0] != 0) bag->Put("constraint.proj_factor", {proj_factor_[0], proj_factor_[1]});
  if (flap_pc_age_ >= 0) {
    // The flaps' block as built (its LU is recomputed from it): a restart
    // continues with the preconditioner of the uninterrupted run, bitwise.
    bag->Put("constraint.flap_block",
             std::vector<double>(flap_block_.data(), flap_block_.data() + flap_block_.size()));
    bag->Put("constraint.flap_block_state",
             {(double)flap_block_.rows(), (double)flap_pc_age_, flap_pc_spring_ ? 1.0 : 0.0});
  }
  if (!rz_.empty()) {
    // The kept products (the preconditioner's): a restart continues bitwise.
    std::vector<double> r = {(double)rz_.size(), recycled_h_};
    for (size_t j = 0; j < rz_.size(); ++j) {
      r.insert(r.end(), rz_[j].begin(), rz_[j].end());
      r.insert(r.end(), rjx_[j].begin(), rjx_[j].end());
    }
    bag->Put("constraint.recycled", r);
  }
  bag->Put("constraint.stats", {slip_max_run_, momentum_error_max_, (double)newton_total_, (double)ksp_total_,
                                (double)solves_total_, (double)steps_, (double)ksp_max_step_,
                                (double)newton_max_step_, (double)backtracks_, (double)reprojects_});
}

void ConstraintCoupling::SaveStepState(StateBag *bag) const {
  bag->Put("constraint.lambda", lambda_);
  bag->Put("constraint.lambda_prev", lambda_prev_);
  bag->Put("constraint.h_prev", h_prev_);
}

PetscErrorCode ConstraintCoupling::LoadStepState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  PetscCall(bag.Get(comm, "constraint.lambda", &lambda_));
  PetscCall(bag.Get(comm, "constraint.lambda_prev", &lambda_prev_));
  PetscCall(bag.Get(comm, "constraint.h_prev", &h_prev_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintCoupling::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  PetscCheck(bag.Has("constraint.lambda"), comm, kErrInput,
             "the checkpoint was written by the paper's scheme (-wall_treatment immersed); it cannot continue with "
             "the wall as the boundary (-wall_treatment boundary)");
  PetscCall(bag.Get(comm, "constraint.lambda", &lambda_));
  PetscCheck(lambda_.size() == 2 * (size_t)Points(), comm, kErrInput,
             "the checkpoint's constraint coupling has %d points; the options give %d", (int)(lambda_.size() / 2),
             (int)Points());
  lambda_prev_.clear();
  h_prev_ = 0;
  if (bag.Has("constraint.lambda_prev")) {
    PetscCall(bag.Get(comm, "constraint.lambda_prev", &lambda_prev_));
    PetscCall(bag.Get(comm, "constraint.h_prev", &h_prev_));
  }
  std::vector<double> s;
  PetscCall(bag.Get(comm, "constraint.stats", &s));
  slip_max_run_ = s[0];
  momentum_error_max_ = s[1];
  newton_total_ = (long long)s[2];
  ksp_total_ = (long long)s[3];
  solves_total_ = (long long)s[4];
  steps_ = (long long)s[5];
  ksp_max_step_ = (PetscInt)s[6];
  newton_max_step_ = (PetscInt)s[7];
  backtracks_ = s.size() > 8 ? (long long)s[8] : 0;
  reprojects_ = s.size() > 9 ? (long long)s[9] : 0;
  rz_.clear();
  rjx_.clear();
  recycled_h_ = 0;
  if (bag.Has("constraint.recycled")) {
    std::vector<double> r;
    PetscCall(bag.Get(comm, "constraint.recycled", &r));
    const size_t m = 2 * (size_t)Points(), k = r.empty() ? 0 : (size_t)r[0];
    PetscCheck(r.size() == 2 + 2 * k * m, comm, kErrInput, "the checkpoint's kept constraint products do not match %d points",
               (int)Points());
    recycled_h_ = r[1];
    for (size_t j = 0; j < k && (PetscInt)j < options.recycle; ++j) {  // as many as this run keeps
      const double *a = r.data() + 2 + 2 * j * m;
      rz_.emplace_back(a, a + m);
      rjx_.emplace_back(a + m, a + 2 * m);
    }
  }
  // The projection factors of the run's first step (a checkpoint written
  // before they were kept: fitted again at the next step, at its points).
  proj_factor_ = {0.0, 0.0};
  if (bag.Has("constraint.proj_factor")) {
    std::vector<double> c;
    PetscCall(bag.Get(comm, "constraint.proj_factor", &c));
    PetscCheck(c.size() == 2 && c[0] > 0 && c[1] > 0, comm, kErrInput,
               "the checkpoint's constraint projection factors are not two positive numbers");
    proj_factor_ = {c[0], c[1]};
  }
  flap_pc_age_ = -1;
  if (bag.Has("constraint.flap_block")) {
    std::vector<double> b, st;
    PetscCall(bag.Get(comm, "constraint.flap_block", &b));
    PetscCall(bag.Get(comm, "constraint.flap_block_state", &st));
    const Eigen::Index m = (Eigen::Index)st[0];
    PetscCheck(m * m == (Eigen::Index)b.size() && m == 2 * (Points() - nb_), comm, kErrInput,
               "the checkpoint's constraint preconditioner has %d rows; the options give %d", (int)m,
               (int)(2 * (Points() - nb_)));
    flap_block_ = Eigen::Map<const Eigen::MatrixXd>(b.data(), m, m);
    flap_lu_.compute(flap_block_);
    flap_pc_age_ = (PetscInt)st[1];
    flap_pc_spring_ = st[2] != 0;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
