#include "cases/taylor_green.hpp"

#include <cmath>


namespace rf {
namespace {
constexpr PetscReal kPi = 3.14159265358979323846;
}

void TaylorGreenCase::SetGridDefaults(GridSpec *spec) const {
  spec->lx = 2 * kPi;
  spec->ly = kPi;
  spec->nx = 32;
  spec->y_uniform = kPi;  // uniform; -grid_y_uniform and -grid_stretch_ratio give a stretched variant
  spec->ny_uniform = 16;
  spec->stretch_ratio = 1.0;
}

PetscErrorCode TaylorGreenCase::SetFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, nullptr, "Taylor-Green vortex (case taylor_green)", nullptr);
  PetscCall(PetscOptionsReal("-reynolds", "Reynolds number", "docs/OPTIONS.md", re_, &re_, nullptr));
  PetscOptionsEnd();
  PetscCheck(re_ > 0, comm, kErrInput, "-reynolds must be positive (got %g)", (double)re_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject TaylorGreenCase::Parameters() const {
  JsonObject o;
  o.Add("reynolds", (double)re_).Add("wavenumber_x", (double)k_).Add("wavenumber_y", (double)l_);
  o.Add("ke_decay_rate_exact", (double)(2 * DecayRate()));
  return o;
}

PetscErrorCode TaylorGreenCase::Build(const BuildContext &ctx, CaseBodies *bodies) {
  PetscFunctionBeginUser;
  k_ = 2 * kPi / ctx.grid->lx;
  l_ = kPi / ctx.grid->ly;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TaylorGreenCase::SetInitialCondition(const InitialState &init) {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *init.grid;
  const PetscReal b = k_ / l_;
  PetscScalar **u, **v, **p;
  PetscCall(DMDAVecGetArray(g.da, init.u, &u));
  PetscCall(DMDAVecGetArray(g.da, init.v, &v));
  PetscCall(DMDAVecGetArray(g.da, init.p, &p));
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      u[j][i] = std::sin(k_ * g.xf[i]) * std::cos(l_ * g.yc[j]);
      v[j][i] = -b * std::cos(k_ * g.xc[i]) * std::sin(l_ * g.yf[j]);
      p[j][i] = 0.25 * (std::cos(2 * k_ * g.xc[i]) + b * b * std::cos(2 * l_ * g.yc[j]));
    }
  PetscCall(DMDAVecRestoreArray(g.da, init.u, &u));
  PetscCall(DMDAVecRestoreArray(g.da, init.v, &v));
  PetscCall(DMDAVecRestoreArray(g.da, init.p, &p));
  FlowNorms n;
  PetscCall(ComputeFlowNorms(g, init.u, init.v, &n));
  ke0_ = n.kinetic_energy;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TaylorGreenCase::ComputeErrors(const RunState &run, PetscReal t, Errors *e) const {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *run.grid;
  const PetscReal F = std::exp(-DecayRate() * t), b = k_ / l_;
  // The pressure of the projection step lives at t - dt/2.
  const PetscReal tp = t - 0.5 * run.dt, Fp = std::exp(-DecayRate() * tp);
  const PetscScalar **u, **v, **p;
  PetscCall(DMDAVecGetArrayRead(g.da, run.fluid->u, &u));
  PetscCall(DMDAVecGetArrayRead(g.da, run.fluid->v, &v));
  PetscCall(DMDAVecGetArrayRead(g.da, run.fluid->p, &p));
  PetscReal mx[3] = {0, 0, 0}, l2[2] = {0, 0};
  // The mean pressure is arbitrary (zero-mean solution); the exact one has zero mean too.
  for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
    for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
      const PetscReal eu = u[j][i] - std::sin(k_ * g.xf[i]) * std::cos(l_ * g.yc[j]) * F;
      mx[0] = PetscMax(mx[0], PetscAbsReal(eu));
      l2[0] += eu * eu * g.dx * g.hy[j];
      if (j > 0) {
        const PetscReal ev = v[j][i] + b * std::cos(k_ * g.xc[i]) * std::sin(l_ * g.yf[j]) * F;
        mx[1] = PetscMax(mx[1], PetscAbsReal(ev));
        l2[1] += ev * ev * g.dx * g.hyc[j];
      }
      const PetscReal ep = p[j][i] - 0.25 * (std::cos(2 * k_ * g.xc[i]) + b * b * std::cos(2 * l_ * g.yc[j])) * Fp * Fp;
      mx[2] = PetscMax(mx[2], PetscAbsReal(ep));
    }
  PetscCall(DMDAVecRestoreArrayRead(g.da, run.fluid->u, &u));
  PetscCall(DMDAVecRestoreArrayRead(g.da, run.fluid->v, &v));
  PetscCall(DMDAVecRestoreArrayRead(g.da, run.fluid->p, &p));
  PetscReal gmx[3], gl2[2];
  PetscCallMPI(MPI_Allreduce(mx, gmx, 3, MPIU_REAL, MPIU_MAX, g.comm));
  PetscCallMPI(MPI_Allreduce(l2, gl2, 2, MPIU_REAL, MPIU_SUM, g.comm));
  const PetscReal area = g.lx * g.ly;
  e->u_max = gmx[0];
  e->v_max = gmx[1];
  e->p_max = gmx[2];
  e->u_l2 = std::sqrt(gl2[0] / area);
  e->v_l2 = std::sqrt(gl2[1] / area);
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> TaylorGreenCase::Columns() const { return {"ke_exact", "err_u_max", "err_v_max"}; }

PetscErrorCode TaylorGreenCase::ColumnValues(const RunState &run, std::vector<double> *values) {
  PetscFunctionBeginUser;
  Errors e;
  PetscCall(ComputeErrors(run, run.t, &e));
  values->push_back(ke0_ * std::exp(-2 * DecayRate() * run.t));
  values->push_back(e.u_max);
  values->push_back(e.v_max);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TaylorGreenCase::AddSummary(const RunState &run, JsonObject *s) {
  PetscFunctionBeginUser;
  Errors e;
  PetscCall(ComputeErrors(run, run.t, &e));
  const PetscReal rate = run.t > 0 ? std::log(ke0_ / run.norms.kinetic_energy) / run.t : 0;
  JsonObject o;
  o.Add("err_u_max", (double)e.u_max).Add("err_v_max", (double)e.v_max).Add("err_vel_max", (double)PetscMax(e.u_max, e.v_max));
  o.Add("err_u_l2", (double)e.u_l2).Add("err_v_l2", (double)e.v_l2).Add("err_p_max", (double)e.p_max);
  o.Add("ke_initial", (double)ke0_).Add("ke_final", (double)run.norms.kinetic_energy);
  const PetscReal exact = 2 * DecayRate();
  o.Add("ke_decay_rate", (double)rate).Add("ke_decay_rate_exact", (double)exact);
  o.Add("ke_decay_rate_rel_error", (double)((rate - exact) / exact));
  s->Add("taylor_green", o);
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
