// Incompressible Navier-Stokes solver: fractional-step projection on the MAC grid.
//
//   du/dt + (u.grad)u = -grad p + (1/Re) lap u + f,   div u = 0.
//
// Time stepping (second order in time for the velocity):
//   u*      = u^n + dt [ b1 R(u^n) + b0 R(u^{n-1}) ] + dt f^n,   R = -N(u) + L(u)/Re,
//             Adams-Bashforth 2 with variable-step weights b1 = 1 + dt/(2 dt_old),
//             b0 = -dt/(2 dt_old); forward Euler on the first step;
//   -V D G p = -V D u* / dt                 (pressure Poisson, PressureSolver);
//   u^{n+1} = u* - dt G p.
// All terms of the predictor are explicit, so the projection commutes with the
// AB2 combination and the discrete velocity is exactly the AB2 solution of the
// projected (divergence-free) system: no splitting error, no pressure boundary
// condition (periodic x, v = 0 on both walls). p is the pressure at t^{n+1/2} to
// first order. Explicit diffusion limits dt to Re / (4 (1/dx^2 + 1/dy_min^2)).
//
// The body force f (an Eulerian density, e.g. spread from an immersed boundary)
// is added by the caller between Predict() and Project(), so that a direct-forcing
// method can see u* first (run/simulation.cpp). Between the two, u* holds
// u* - dt G p^n (-pressure_in_predictor, the default): the forcing then sees
// the velocity the projection will leave, to O(dt (p^{n+1} - p^n)), instead of
// one missing the pressure that balances the load on a thin body, and the
// slip after the projection stays small. Project() adds dt G p^n back, so for
// a given force the step is unchanged.
//
// The Poisson solve starts from the A-norm projection of its solution onto
// the last K solutions (-pressure_guess_history, fluid/projection_guess.hpp),
// which contains every extrapolation of them.
//
// With SeparateForcePressure() (the constraint coupling) the pressure is the
// sum p = p_flow + p_force: Project() solves with the pressure KSP for the
// flow's part alone (u* without the Lagrangian forces), warm-started from
// the projection onto p_flow's own last solutions, and the forces' part is added by AddProjected()
// from exact solves (ProjectField). The flow's part changes smoothly in time
// and the warm start holds; the forces' part changes from step to step with
// the flaps and would cost the iterative solver several iterations per step
// (docs/PERFORMANCE.md).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "fluid/operators.hpp"
#include "io/checkpoint.hpp"
#include "fluid/pressure_solver.hpp"

namespace rf {

class FluidSolver {
 public:
  FluidSolver() = default;
  FluidSolver(const FluidSolver &) = delete;
  FluidSolver &operator=(const FluidSolver &) = delete;
  ~FluidSolver();

  PetscErrorCode Create(const StaggeredGrid &g, PetscReal reynolds);

  // u_star = u^n + dt * AB2(R). On return u_star, v_star hold the predicted velocity
  // without body force.
  PetscErrorCode Predict(PetscReal dt);
  // u_star += dt * (fx, fy).
  PetscErrorCode AddBodyForce(PetscReal dt, Vec fx, Vec fy);
  // u_star += du at every u-face: the impulse over the step of a uniform body
  // force in x, e.g. the frame's -dU_w/dt e_x in the frame translating with
  // the wall, applied exactly as du = -(U_w(t + dt) - U_w(t)) so that a uniform
  // flow keeps u + U_w exactly. A uniform field is divergence free and, x
  // being periodic, no gradient: the projection leaves it.
  PetscErrorCode AddUniformImpulse(PetscReal du);
  // Pressure solve and correction. On return (u, v) is divergence free to the
  // Poisson tolerance and p holds the new pressure; the step counter advances.
  PetscErrorCode Project(PetscReal dt);
  // After Project() and a further body force added to u_star (which Project
  // leaves as the forced predictor, without pressure): the pressure solve and
  // correction again, from the last pressure as the initial guess. The step
  // counter and the earlier solutions (the initial guesses' basis) are unchanged.
  PetscErrorCode Reproject(PetscReal dt);

  // Project() solves for the flow's part of the pressure only (see above);
  // called once, before the first step. Not with -pressure_fft: the exact
  // solver needs no warm start, and the separation would cost it one more
  // solve per step. SeparatesForcePressure() tells which.
  PetscErrorCode SeparateForcePressure();
  bool SeparatesForcePressure() const { return p_flow_ != nullptr; }
  // After a restart from a checkpoint without the flow's part (written before
  // it was kept): start it from the whole pressure (a worse initial guess for
  // the next solves, the same answer to the solver's tolerance).
  PetscErrorCode ResetFlowPressure();

  // The discrete projection P of a velocity field (du, dv), in place:
  // (du, dv) -= G phi with -V D G phi = -V D (du, dv), phi by the exact
  // FFT-tridiagonal solver (PressureSolver::SolveExact, whatever the pressure
  // KSP). The state (u, v, p) and the step counter are untouched; phi is scratch. For
  // the operator J P S of the constraint coupling (coupling/constraint.hpp):
  // the velocity increment of a Lagrangian force increment. Logged under the
  // caller's event (the constraint's RF_ConstraintField), not the flow's
  // RF_Poisson / RF_Projection, so that those are the flow's alone.
  // With rows [j0, j1) given, du and dv are zero outside those rows (a spread
  // field: IBTransfer::Rows), and the right side is formed there alone, from
  // the global vectors (no ghost exchange), where those rows cross no rank's
  // boundary (else as without them); the same result to the bit.
  PetscErrorCode ProjectField(Vec du, Vec dv, PetscInt j0 = 0, PetscInt j1 = PETSC_MAX_INT);
  // The potential phi of the last ProjectField() (valid until the next call).
  Vec FieldPotential() const { return phi_; }
  // Exchanges that potential with *x (a vector of the same layout) instead
  // of copying it: the next ProjectField() overwrites what *x held.
  void ExchangeFieldPotential(Vec *x) { std::swap(phi_, *x); }
  // After Project(): the state moved by a combination of projected increments,
  // as Reproject() would move it for u_star += sum c_k (du_k, dv_k) but with no
  // Poisson solve: (u, v) += sum c_k (wu_k, wv_k) and p += sum c_k phi_k / dt,
  // (wu_k, wv_k) = P (du_k, dv_k) and phi_k its potential (ProjectField). The
  // projection being linear, the result is Reproject()'s to the Poisson
  // solve's tolerance and the increments' round-off (the increments' solves are exact). The caller adds the increments to
  // u_star itself.
  PetscErrorCode AddProjected(PetscInt m, const PetscScalar *c, const Vec *wu, const Vec *wv, const Vec *phi,
                              PetscReal dt);

  // Largest dt for which explicit diffusion (AB2) is stable.
  PetscReal DiffusionDtLimit() const;
  // max |D u| over the cells (the divergence of the current velocity).
  PetscErrorCode MaxDivergence(PetscReal *maxdiv);

  // Checkpoint: the grid vectors of the state (velocity, pressure, the flow's
  // part of the pressure where it is kept, the AB2 history), the pressure
  // solves' last solutions (their initial guesses, ProjectionGuess) and the
  // scalars. Reading one: PrepareLoad(bag) (the number of those solutions),
  // then the vectors (OptionalCheckpointVecs() may be missing: an older
  // checkpoint), FinishLoad(missing), LoadState(bag).
  std::vector<std::pair<std::string, Vec>> CheckpointVecs();
  std::vector<std::string> OptionalCheckpointVecs() const;
  PetscErrorCode PrepareLoad(MPI_Comm comm, const StateBag &bag);
  void FinishLoad(const std::vector<std::string> &missing);
  // The state a retried step starts again from: CheckpointVecs() without the
  // earlier solutions (LoadState forgets those the failed attempt added).
  std::vector<std::pair<std::string, Vec>> StepVecs();
  void SaveState(StateBag *bag) const;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag);

  const StaggeredGrid *grid = nullptr;
  PetscReal reynolds = 0;
  Vec u = nullptr, v = nullptr, p = nullptr;  // state (global vectors of grid->da)
  Vec u_star = nullptr, v_star = nullptr;     // predicted velocity
  Vec ul = nullptr, vl = nullptr;             // ghosted work vectors
  PressureSolver pressure;
  PetscInt steps = 0;

 private:
  Vec ru_ = nullptr, rv_ = nullptr, ru_old_ = nullptr, rv_old_ = nullptr;
  Vec rhs_ = nullptr, pl_ = nullptr;
  Vec phi_ = nullptr, phil_ = nullptr;  // ProjectField's potential (global, local)
  Vec p_flow_ = nullptr;  // SeparateForcePressure(): the flow's part of p (the pressure KSP's unknown)
  PetscReal dt_old_ = 0;
  bool have_old_ = false;
  bool pressure_in_star_ = false;  // u* holds -dt G p^n (Predict) until Project
  PetscErrorCode ProjectionRhs(PetscReal dt);
  PetscErrorCode Correct(PetscReal dt);
};

}  // namespace rf
