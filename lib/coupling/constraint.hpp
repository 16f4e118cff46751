// The constraint coupling (MODEL.md section 10): the immersed-boundary
// projection method of Taira & Colonius (2007, J. Comput. Phys. 225, 2118-2137,
// doi:10.1016/j.jcp.2007.03.005) with the elastic flaps' implicit response in
// the Schur complement (Goza & Colonius 2017, J. Comput. Phys. 336, 401-411,
// doi:10.1016/j.jcp.2017.02.027), in the frame of the wall, whose flat part is
// the domain's no-slip bottom (coupling/coupling.hpp, -wall_treatment boundary).
//
// Unknowns: lambda, the force per unit length each Lagrangian point exerts on
// the fluid (fluid scaling), two per point, at the buckle's points (at rest in
// the wall's frame) and the flaps' nodes 1 .. n-1 (node 0 is the clamp, at rest
// on the wall). A step solves
//     R(lambda) = J P (u* + h S lambda) - V(lambda) = 0,
// J and S the transfer at the points of t^n (ib/transfer.hpp, adjoint), P the
// discrete projection, V = 0 at the buckle and, at the flaps, their velocity
// X_t^{n+1} after their step under the external acceleration
//     -lambda / eps - dU_w/dt e_x  (+ gravity, damping)
// (the frame's force on their excess line density, the filament scaling's unit
// mass; eps = rho_1 / (rho_f L)). The fluid feels S lambda and the flaps
// -lambda / eps, the same force: momentum is exchanged exactly.
//
// Newton's method from lambda^n + (h / h_prev) (lambda^n - lambda^{n-1}) / 2
// (half the linear extrapolation; see AfterPredictor). Each iteration solves
//     (h J P S - dV/dlambda) delta = -R          (the Schur complement)
// with GMRES (PETSc KSP, prefix -constraint_), matrix-free: one spreading, one
// Poisson solve (FluidSolver::ProjectField) and one interpolation per product,
// dV/dlambda from FilamentSystem::LinearResponse. Right preconditioner, block
// diagonal:
//     buckle:  h J_b P S_b, exact: constant in the wall's frame, assembled with
//              one Poisson solve per unknown at the first step and factored
//              once (again only if h changes);
//     flaps:   h C J_f S_f - dV/dlambda (the Gram matrix, without the
//              projection, scaled by C, plus the flaps' response), assembled
//              and factored (dense LU) every -constraint_pc_interval steps and
//              when the tip spring's state changes; C = diag(c_u, c_v) per
//              velocity component, the least-squares multiple of J_f S_f that
//              fits the exact J_f P S_f over the Gram's entries, fitted once,
//              at the run's first step (one Poisson solve per unknown,
//              FitProjectionFactors): the projection takes about half of a
//              point force's velocity (0.42 / 0.55 in the production case; the
//              2-D average of its symbol I - k k^T / |k|^2 is 1/2), which the
//              unscaled Gram block missed (GMRES iterations per step in the
//              production case at dt 5.2e-4: 1.80 -> 1.44 on 1 rank, 1.86 ->
//              1.48 on 2);
// and on the span of the last steps' products (up to 32, their flow part h J P
// S z kept, the flaps' response to z recomputed), the exact inverse: the
// directions the block diagonal misses (the projection's coupling between the
// points) are those GMRES needed in the steps before (BuildRecycled; 4.07 ->
// 1.80 GMRES iterations per step in the production case at dt 5.2e-4, with
// the flaps' block unscaled).
// Then lambda += delta and u^{n+1} = P (u* + h S lambda), without a further
// Poisson solve: right preconditioning makes delta a combination sum c_k z_k of
// the products' arguments, whose fields h P S z_k GMRES has computed and kept,
// so u^{n+1} += sum c_k h P S z_k (FluidSolver::AddProjected; Reproject only
// where that fit fails). GMRES stops when the 2-norm of its residual, or the
// largest point's (computed from the same kept products), is at most 0.8
// -constraint_tol, 5 times less in each further Newton iteration of a step.
// The flaps' step is taken again, until the largest slip |R| over every point
// is at most -constraint_tol (velocity scale U). The flaps' step is the
// consistent one (FilamentSystem::consistent: the constraint forces along the
// final edges), a smooth function of lambda while the tip spring keeps its
// state, and dV/dlambda its exact derivative, so Newton's convergence is
// quadratic (with the Gauss-Newton path's step of before it was linear at
// best and stalled at taut tip-spring events: docs/notebook/
// 2026-12-22-consistent-flap-step.md). No gains: the slip is the solver's
// residual. A solve that does not get there ends the run (status 2).
#pragma once

#include <petscksp.h>

#include <Eigen/Dense>

#include <array>

#include "coupling/coupling.hpp"
#include "ib/transfer.hpp"

namespace rf {

struct ConstraintOptions {
  double tol = 1e-5;          // -constraint_tol: on the largest slip over all points
  PetscInt newton_max = 20;   // -constraint_newton_max: Newton iterations per step
  PetscInt pc_interval = 10;  // -constraint_pc_interval: steps between rebuilds of the flaps' preconditioner block
  // -constraint_recycle: products of the previous steps kept for the
  // preconditioner (BuildRecycled). The production case at dt 5.2e-4, 1500
  // steps from rest: 4.07 GMRES iterations per step with none, 2.11 with 16,
  // 1.80 with 32, 1.66 with 48, 1.53 with 64; each costs the flaps' linear
  // response once per Newton iteration (then about 0.011 ms each; since
  // 2026-12-23 all of them in one solve with many right sides), so 32: in one
  // batch of runs (contended, FFT, 1 rank) the step took 0.81 of its time
  // without, as with 48, 0.89 with 64; against the flow alone of the same
  // benchmark run 2.33 times its step instead of 2.85 (docs/notebook/
  // 2026-12-23-cost-per-step.md, the figures of 2026-12-22).
  PetscInt recycle = 32;
  PetscInt startup_levels = 6;  // -constraint_startup_levels: the first step in sub-steps down to h / 2^L
  PetscErrorCode SetFromOptions(MPI_Comm comm);
};

class ConstraintCoupling : public Coupling {
 public:
  ConstraintCoupling() = default;
  ConstraintCoupling(const ConstraintCoupling &) = delete;
  ConstraintCoupling &operator=(const ConstraintCoupling &) = delete;
  ~ConstraintCoupling() override;

  const char *Name() const override { return "constraint"; }
  PetscErrorCode Setup(const CouplingTargets &targets) override;
  PetscErrorCode BeforePredictor(double t, double h) override;
  PetscErrorCode AfterPredictor(double t, double h) override;
  PetscInt StartupLevels() const override { return options.startup_levels; }

  SlipReport FlapSlip() const override { return flap_slip_; }
  PetscErrorCode WallSlip(double *slip) override {
    *slip = buckle_slip_;  // the solve's residual at the buckle's points
    return PETSC_SUCCESS;
  }
  const std::vector<double> &WallForce() const override { return wall_force_; }
  // The flaps' projection factors (u, v) of the preconditioner (0 before the first step).
  const std::array<double, 2> &ProjectionFactors() const { return proj_factor_; }

  std::vector<std::string> Columns() const override;
  void ColumnValues(std::vector<double> *values) const override;
  void AddSummary(JsonObject *wall, JsonObject *flaps) const override;
  void SaveState(StateBag *bag) const override;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag) override;
  // A retried step's start: the multipliers and the guess's history only (the
  // preconditioner and the counters go on; the counters count what was done).
  bool Recoverable() const override { return true; }
  void SaveStepState(StateBag *bag) const override;
  PetscErrorCode LoadStepState(MPI_Comm comm, const StateBag &bag) override;

  ConstraintOptions options;

 private:
  // The points: the buckle's nb_ first, then every flap's nodes 1 .. n-1.
  PetscInt Points() const { return (PetscInt)ds_.size(); }
  PetscErrorCode SetPoints();
  // The flaps' step (uncommitted) under the forces lambda_, at time t, step h;
  // diverged (if asked for): whether it diverged, the same on every rank.
  PetscErrorCode StepFlaps(double t, double h, bool *diverged = nullptr);
  // R = J u - V at every point; returns the largest |R_k| (the same on every rank).
  PetscErrorCode Residual(double *rmax);
  // y = (h J P S - dV/dlambda) x (KSP's operator) and the preconditioner.
  static PetscErrorCode MultShell(Mat A, Vec x, Vec y);
  static PetscErrorCode ApplyPC(PC pc, Vec x, Vec y);
  static PetscErrorCode ConvergedAll(KSP ksp, PetscInt it, PetscReal rnorm, KSPConvergedReason *reason, void *ctx);
  PetscErrorCode Mult(const double *x, double *y);
  // (fx_, fy_) = P h S x, the projected field of the forces x at the points
  // (its potential in FluidSolver::FieldPotential()).
  PetscErrorCode ProjectForces(const double *x);
  PetscErrorCode FlapResponse(const double *x, std::vector<double> *dV);  // dV/dlambda x at the flaps' rows
  // The same for the columns of X (2 Points() x K) at once (one solve with K right sides).
  PetscErrorCode FlapResponse(const Eigen::MatrixXd &X, Eigen::MatrixXd *dV);
  // The force (fluid scaling) that the flaps take at unknown m: lambda_[m], or
  // at second order its extrapolation to t^{n+1}.
  double FlapForce(PetscInt m) const {
    return flap_beta_ == 0 ? lambda_[m] : lambda_[m] + flap_beta_ * (lambda_[m] - lambda_prev_[m]);
  }
  // A = J P S between the points [offset, offset + count) (2 count square):
  // one spreading, Poisson solve and interpolation per unknown.
  PetscErrorCode ExactBlock(PetscInt offset, PetscInt count, Eigen::MatrixXd *A);
  PetscErrorCode AssembleBucklePC();
  // proj_factor_ from the flaps' exact block at the current points.
  PetscErrorCode FitProjectionFactors();
  PetscErrorCode AssembleFlapPC();
  PetscErrorCode UpdateSlipReports();
  // Keeps the product's argument z and its field h P S z (with potential).
  PetscErrorCode RecordProduct(const double *z);
  // delta as sum c_k z_k over the recorded products; false where it is not in
  // their span (to 1e-10 relative), the same answer on every rank.
  PetscErrorCode FitProducts(const std::vector<double> &delta, std::vector<PetscScalar> *c, bool *fitted);
  bool FitLocal(const double *delta, std::vector<double> *c) const;  // this rank's fit
  // The largest point's slip |b - A x| of GMRES's current iterate x, from the
  // products kept (no Poisson solve); infinity where x does not fit them.
  PetscErrorCode LinearSlip(KSP ksp, double *smax);

  CouplingTargets tg_;
  // J (the velocity read at the points) and S (the forces spread): the same
  // points at first order, apart at second (SetPoints()).
  IBTransfer transfer_, spread_;
  bool second_order_ = false;  // the flaps' four-level step (Filament::time_order 2)
  double flap_beta_ = 0;       // the flaps' force: lambda + flap_beta_ (lambda - lambda_prev_)
  PetscInt nb_ = 0;                          // buckle points
  std::vector<PetscInt> flap_offset_;        // point index of each flap's node 1
  std::vector<double> xy_, ds_;              // points (2 per point) and Lagrangian weights
  std::vector<double> lambda_, U_, V_, R_;   // 2 per point
  std::vector<double> lambda_prev_;          // the previous step's lambda (the initial guess's extrapolation)
  double h_prev_ = 0;                        // and its step
  Vec fx_ = nullptr, fy_ = nullptr;          // work fields of the products
  // The current GMRES solve's products: arguments z_k and fields h P S z_k
  // (u, v and the potential), so that the Newton update moves the flow with
  // no further Poisson solve (FluidSolver::AddProjected).
  std::vector<std::vector<double>> kz_, kaz_;  // arguments z_k and products A z_k
  std::vector<std::vector<double>> kjx_;       // and their flow part h J P S z_k
  std::vector<Vec> kwu_, kwv_, kphi_;
  size_t kused_ = 0;
  Mat A_ = nullptr;
  KSP ksp_ = nullptr;
  Vec kx_ = nullptr, kb_ = nullptr;          // KSP's solution and right side (sequential)
  double h_ = 0;                             // the step being taken
  double gmres_target_ = 0;                  // GMRES's absolute tolerance of the current Newton iteration
  Eigen::MatrixXd buckle_block_;             // J_b P S_b (2 nb square), assembled at the first step
  Eigen::MatrixXd flap_block_;               // h c J_f S_f - dV/dlambda as last built (checkpointed)
  // c per velocity component: the flaps' block J_f P S_f fitted by c J_f S_f
  // (least squares over the Gram's entries) at the run's first step
  // (checkpointed); 0 until then.
  std::array<double, 2> proj_factor_ = {0.0, 0.0};
  Eigen::PartialPivLU<Eigen::MatrixXd> buckle_lu_, flap_lu_;
  // Recycled products of the previous steps: arguments z and flow parts
  // h J P S z; the preconditioner inverts A on the span of the products
  // (BuildRecycled).
  std::vector<std::vector<double>> rz_, rjx_;
  double recycled_h_ = 0;                    // the step size they were made with
  Eigen::MatrixXd rw_, rzm_;                 // W = [w_j] and Z = [z_j] of the current Newton iteration
  Eigen::LLT<Eigen::MatrixXd> rg_;            // W^T W + mu^2 I
  PetscErrorCode BuildRecycled();
  void KeepRecycled();
  void *converged_ctx_ = nullptr;            // KSPConvergedDefault's context
  double buckle_pc_h_ = 0;                   // h of the buckle block's factor (its matrix is h J_b P S_b)
  PetscInt flap_pc_age_ = -1;                // steps since the flaps' block was built (-1: never)
  bool flap_pc_spring_ = false;              // the spring's state it was built with
  std::vector<double> wall_force_;
  SlipReport flap_slip_;
  double buckle_slip_ = 0, slip_max_ = 0, momentum_error_ = 0, momentum_error_max_ = 0;
  double slip_max_run_ = 0;
  PetscInt newton_last_ = 0, ksp_last_ = 0, solves_last_ = 0;
  long long backtracks_ = 0;                 // Newton steps halved (the flaps' step diverged)
  long long reprojects_ = 0;                 // Newton updates that took a Poisson solve (fit failed)
  long long newton_total_ = 0, ksp_total_ = 0, solves_total_ = 0, steps_ = 0;
  PetscInt ksp_max_step_ = 0, newton_max_step_ = 0;
};

}  // namespace rf
