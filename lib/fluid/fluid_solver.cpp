#include "fluid/fluid_solver.hpp"

#include <algorithm>
#include <vector>

#include "core/log_events.hpp"

namespace rf {

// The pressure solves' kept solutions in checkpoints: their vectors' names
// (p_guess_0, ...) and their bag entry.
static const char *const kGuessVecs = "p_guess";
static const char *const kGuessKey = "pressure.guess";

FluidSolver::~FluidSolver() {
  Vec *vecs[] = {&u,   &v,   &p,   &u_star, &v_star, &ul,   &vl,    &ru_,    &rv_,
                 &ru_old_, &rv_old_, &rhs_, &pl_, &p_flow_, &phi_, &phil_};
  for (Vec *x : vecs) (void)VecDestroy(x);
}

PetscErrorCode FluidSolver::Create(const StaggeredGrid &g, PetscReal re) {
  PetscFunctionBeginUser;
  grid = &g;
  reynolds = re;
  PetscCheck(re > 0, g.comm, kErrInput, "the Reynolds number must be positive (got %g)", (double)re);
  PetscCall(DMCreateGlobalVector(g.da, &u));
  PetscCall(PetscObjectSetName((PetscObject)u, "u"));
  Vec *globals[] = {&v, &p, &u_star, &v_star, &ru_, &rv_, &ru_old_, &rv_old_, &rhs_};
  for (Vec *x : globals) PetscCall(VecDuplicate(u, x));
  PetscCall(PetscObjectSetName((PetscObject)v, "v"));
  PetscCall(PetscObjectSetName((PetscObject)p, "p"));
  PetscCall(DMCreateLocalVector(g.da, &ul));
  PetscCall(VecDuplicate(ul, &vl));
  PetscCall(VecDuplicate(ul, &pl_));
  PetscCall(pressure.Create(g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal FluidSolver::DiffusionDtLimit() const {
  const PetscReal dymin = grid->MinDy();
  return reynolds / (4.0 * (1.0 / (grid->dx * grid->dx) + 1.0 / (dymin * dymin)));
}

PetscErrorCode FluidSolver::Predict(PetscReal dt) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().momentum, 0, 0, 0, 0));
  PetscCall(FillVelocityGhosts(*grid, u, v, ul, vl));
  PetscCall(MomentumRHS(*grid, ul, vl, 1.0 / reynolds, ru_, rv_));
  PetscCall(VecCopy(u, u_star));
  PetscCall(VecCopy(v, v_star));
  if (have_old_) {
    const PetscReal b1 = dt * (1.0 + 0.5 * dt / dt_old_), b0 = -dt * 0.5 * dt / dt_old_;
    PetscCall(VecAXPBYPCZ(u_star, b1, b0, 1.0, ru_, ru_old_));
    PetscCall(VecAXPBYPCZ(v_star, b1, b0, 1.0, rv_, rv_old_));
  } else {
    PetscCall(VecAXPY(u_star, dt, ru_));
    PetscCall(VecAXPY(v_star, dt, rv_));
  }
  std::swap(ru_, ru_old_);
  std::swap(rv_, rv_old_);
  dt_old_ = dt;
  have_old_ = true;
  // The forcing is computed on u* - dt G p^n, which already holds the pressure
  // that balances the normal load on a thin body; Project() adds it back.
  pressure_in_star_ = pressure.in_predictor && steps > 0;
  if (pressure_in_star_) {
    PetscCall(DMGlobalToLocalBegin(grid->da, p, INSERT_VALUES, pl_));
    PetscCall(DMGlobalToLocalEnd(grid->da, p, INSERT_VALUES, pl_));
    PetscCall(SubtractGradient(*grid, pl_, dt, u_star, v_star));
  }
  PetscCall(PetscLogEventEnd(Events().momentum, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::AddBodyForce(PetscReal dt, Vec fx, Vec fy) {
  PetscFunctionBeginUser;
  PetscCall(VecAXPY(u_star, dt, fx));
  PetscCall(VecAXPY(v_star, dt, fy));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::AddUniformImpulse(PetscReal du) {
  PetscFunctionBeginUser;
  PetscCall(VecShift(u_star, du));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::Project(PetscReal dt) {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *grid;
  PetscCall(PetscLogEventBegin(Events().projection, 0, 0, 0, 0));
  if (pressure_in_star_) PetscCall(SubtractGradient(g, pl_, -dt, u_star, v_star));  // pl_ holds p^n (Predict)
  pressure_in_star_ = false;
  PetscCall(ProjectionRhs(dt));
  PetscCall(PetscLogEventEnd(Events().projection, 0, 0, 0, 0));

  PetscCall(PetscLogEventBegin(Events().poisson, 0, 0, 0, 0));
  Vec x = p_flow_ ? p_flow_ : p;  // the KSP's unknown: the flow's part, or the whole pressure
  // The initial guess: the A-norm projection of the solution onto the last
  // -pressure_guess_history solutions (fluid/projection_guess.hpp), which
  // holds every extrapolation of them; at dt 5.2e-4 with BoomerAMG the retina
  // case's flow part took 1.68 iterations per step with the quadratic
  // extrapolation 3 x^n - 3 x^{n-1} + x^{n-2} (2.07 with the linear one), and
  // takes 1.34 with K = 10; the Taylor-Green flow 0.72 with the linear one,
  // 0.25 (docs/NUMERICS.md).
  PetscCall(pressure.guess.Form(rhs_, x));
  PetscCall(pressure.Solve(rhs_, x, steps + 1));
  PetscCall(pressure.guess.Add(x));
  if (p_flow_) PetscCall(VecCopy(p_flow_, p));  // the forces' part follows (AddProjected)
  PetscCall(PetscLogEventEnd(Events().poisson, 0, 0, 0, 0));

  PetscCall(PetscLogEventBegin(Events().projection, 0, 0, 0, 0));
  PetscCall(Correct(dt));
  ++steps;
  PetscCall(PetscLogEventEnd(Events().projection, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::Reproject(PetscReal dt) {
  PetscFunctionBeginUser;
  PetscCheck(steps > 0 && !pressure_in_star_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Reproject() needs Project() first");
  PetscCall(PetscLogEventBegin(Events().projection, 0, 0, 0, 0));
  PetscCall(ProjectionRhs(dt));
  PetscCall(PetscLogEventEnd(Events().projection, 0, 0, 0, 0));
  PetscCall(PetscLogEventBegin(Events().poisson, 0, 0, 0, 0));
  PetscCall(pressure.Solve(rhs_, p, steps));  // p^{n+1} of the first solve is the initial guess
  PetscCall(PetscLogEventEnd(Events().poisson, 0, 0, 0, 0));
  PetscCall(PetscLogEventBegin(Events().projection, 0, 0, 0, 0));
  PetscCall(Correct(dt));
  PetscCall(PetscLogEventEnd(Events().projection, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::SeparateForcePressure() {
  PetscFunctionBeginUser;
  if (pressure.fft) PetscFunctionReturn(PETSC_SUCCESS);
  if (!p_flow_) PetscCall(VecDuplicate(p, &p_flow_));
  PetscCall(ResetFlowPressure());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::ResetFlowPressure() {
  PetscFunctionBeginUser;
  PetscCheck(p_flow_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "ResetFlowPressure() needs SeparateForcePressure() first");
  PetscCall(VecCopy(p, p_flow_));
  pressure.guess.Clear();  // the levels were of the whole pressure
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::ProjectField(Vec du, Vec dv, PetscInt j0, PetscInt j1) {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *grid;
  if (!phi_) {
    PetscCall(VecDuplicate(p, &phi_));
    PetscCall(VecDuplicate(pl_, &phil_));  // not pl_: it holds p^n between Predict() and Project()
  }
  // The divergence is nonzero in the cells of rows [j0 - 1, j1) at most (a
  // cell's v-faces j and j + 1); of those, this rank's.
  const PetscInt c0 = std::max(g.ys, j0 - 1), c1 = std::min(g.ys + g.ym, j1);
  // The same decision on every rank (the other path is collective): rows
  // whole on every rank (x-periodic neighbours local), and no rank's first
  // row b > 0 in [j0, j1] (the cell below it, another rank's, would need v at b).
  PetscInt px, py;
  const PetscInt *ly;
  PetscCall(DMDAGetInfo(g.da, nullptr, nullptr, nullptr, nullptr, &px, &py, nullptr, nullptr, nullptr, nullptr,
                        nullptr, nullptr, nullptr));
  PetscCall(DMDAGetOwnershipRanges(g.da, nullptr, &ly, nullptr));
  bool local = px == 1 && j1 <= g.ny;
  for (PetscInt r = 0, b = 0; r + 1 < py; ++r) {
    b += ly[r];
    if (b >= j0 && b <= j1) local = false;
  }
  if (local) {
    // Those cells from the global vectors: in x the rows are whole (periodic
    // neighbour local), in y a cell's upper face is this rank's or the top
    // (v = 0); v = 0 on the wall, as FillVelocityGhosts sets it.
    // Divergence()'s rows (DivergenceRow), with the scaling.
    PetscCall(VecSet(rhs_, 0.0));
    const PetscScalar **u, **v;
    PetscScalar **r;
    PetscCall(DMDAVecGetArrayRead(g.da, du, &u));
    PetscCall(DMDAVecGetArrayRead(g.da, dv, &v));
    PetscCall(DMDAVecGetArray(g.da, rhs_, &r));
    const PetscReal idx = 1.0 / g.dx;
    const PetscInt n = g.nx;
    const std::vector<PetscScalar> zero(n, 0.0);
    for (PetscInt j = c0; j < c1; ++j) {
      const PetscReal ihy = 1.0 / g.hy[j], s = ProjectionRowScale(g, j, 1.0);
      DivergenceRow(u[j], u[j][0], j == 0 ? zero.data() : v[j], j + 1 == g.ny ? zero.data() : v[j + 1], idx, ihy, s,
                    0, n, r[j]);
    }
    PetscCall(DMDAVecRestoreArrayRead(g.da, du, &u));
    PetscCall(DMDAVecRestoreArrayRead(g.da, dv, &v));
    PetscCall(DMDAVecRestoreArray(g.da, rhs_, &r));
  } else {
    PetscCall(FillVelocityGhosts(g, du, dv, ul, vl));
    PetscCall(ProjectionSource(g, ul, vl, 1.0, rhs_));
  }
  PetscCall(pressure.SolveExact(rhs_, phi_));
  PetscCall(DMGlobalToLocalBegin(g.da, phi_, INSERT_VALUES, phil_));
  PetscCall(DMGlobalToLocalEnd(g.da, phi_, INSERT_VALUES, phil_));
  PetscCall(SubtractGradient(g, phil_, 1.0, du, dv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::AddProjected(PetscInt m, const PetscScalar *c, const Vec *wu, const Vec *wv,
                                         const Vec *phi, PetscReal dt) {
  PetscFunctionBeginUser;
  PetscCheck(steps > 0 && !pressure_in_star_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "AddProjected() needs Project() first");
  if (m == 0) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscLogEventBegin(Events().projection, 0, 0, 0, 0));
  std::vector<PetscScalar> cp(c, c + m);
  PetscCall(VecMAXPY(u, m, cp.data(), const_cast<Vec *>(wu)));
  PetscCall(VecMAXPY(v, m, cp.data(), const_cast<Vec *>(wv)));
  for (PetscScalar &x : cp) x /= dt;
  PetscCall(VecMAXPY(p, m, cp.data(), const_cast<Vec *>(phi)));
  PetscCall(PetscLogEventEnd(Events().projection, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// rhs = -V D u* / dt (V the cell's area).
PetscErrorCode FluidSolver::ProjectionRhs(PetscReal dt) {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *grid;
  PetscCall(FillVelocityGhosts(g, u_star, v_star, ul, vl));
  PetscCall(ProjectionSource(g, ul, vl, dt, rhs_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// u = u* - dt G p.
PetscErrorCode FluidSolver::Correct(PetscReal dt) {
  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocalBegin(grid->da, p, INSERT_VALUES, pl_));
  PetscCall(DMGlobalToLocalEnd(grid->da, p, INSERT_VALUES, pl_));
  PetscCall(VecCopy(u_star, u));
  PetscCall(VecCopy(v_star, v));
  PetscCall(SubtractGradient(*grid, pl_, dt, u, v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::pair<std::string, Vec>> FluidSolver::StepVecs() {
  std::vector<std::pair<std::string, Vec>> vecs = {{"u", u}, {"v", v}, {"p", p}, {"rhs_u_old", ru_old_}, {"rhs_v_old", rv_old_}};
  if (p_flow_) vecs.emplace_back("p_flow", p_flow_);
  return vecs;
}

std::vector<std::pair<std::string, Vec>> FluidSolver::CheckpointVecs() {
  auto vecs = StepVecs();
  for (const auto &nv : pressure.guess.CheckpointVecs(kGuessVecs)) vecs.push_back(nv);
  return vecs;
}

std::vector<std::string> FluidSolver::OptionalCheckpointVecs() const {
  std::vector<std::string> names = pressure.guess.AllNames(kGuessVecs);
  names.push_back("p_flow");
  return names;
}

PetscErrorCode FluidSolver::PrepareLoad(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  PetscCall(pressure.guess.PrepareLoad(comm, kGuessKey, bag));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void FluidSolver::FinishLoad(const std::vector<std::string> &missing) { pressure.guess.FinishLoad(missing, kGuessVecs); }

void FluidSolver::SaveState(StateBag *bag) const {
  bag->Put("fluid.steps", (double)steps);
  bag->Put("fluid.dt_old", dt_old_);
  bag->Put("fluid.have_old", have_old_ ? 1.0 : 0.0);
  pressure.guess.SaveState(kGuessKey, bag);
  bag->Put("pressure.stats", {(double)pressure.total_iterations, (double)pressure.solves,
                              (double)pressure.last_iterations});
}

PetscErrorCode FluidSolver::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  double h;
  PetscCall(bag.GetAs(comm, "fluid.steps", &steps));
  PetscCall(bag.Get(comm, "fluid.dt_old", &dt_old_));
  PetscCall(bag.Get(comm, "fluid.have_old", &h));
  have_old_ = h != 0;
  // A retried step's start (Simulation::RestoreStepStart): the levels its
  // failed attempt added are forgotten.
  PetscCall(pressure.guess.Rewind(comm, kGuessKey, bag));
  std::vector<double> st;
  PetscCall(bag.Get(comm, "pressure.stats", &st));
  pressure.total_iterations = (PetscInt)st[0];
  pressure.solves = (PetscInt)st[1];
  pressure.last_iterations = (PetscInt)st[2];
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FluidSolver::MaxDivergence(PetscReal *maxdiv) {
  PetscFunctionBeginUser;
  PetscCall(FillVelocityGhosts(*grid, u, v, ul, vl));
  PetscCall(Divergence(*grid, ul, vl, rhs_));
  PetscCall(VecNorm(rhs_, NORM_INFINITY, maxdiv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
