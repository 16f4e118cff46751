#include "cases/stokes_layer.hpp"

#include <algorithm>
#include <cmath>


namespace rf {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

void StokesLayerCase::SetGridDefaults(GridSpec *spec) const {
  spec->lx = 0.1;  // six cells of the paper's dx: the flow is one-dimensional
  spec->nx = 6;
  spec->no_slip_bottom = wall_opt_.treatment == WallTreatment::Boundary;  // the wall is the bottom
}

PetscErrorCode StokesLayerCase::SetFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscCall(phys_.SetFromOptions(comm, false));
  PetscCall(wall_opt_.SetFromOptions(comm, true));
  omega_ = 2 * kPi / phys_.period;
  k_ = std::sqrt(omega_ * phys_.reynolds / 2);
  heights_ = {0.5 / k_, 1.0 / k_, 2.0 / k_};
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StokesLayerCase::Build(const BuildContext &ctx, CaseBodies *bodies) {
  PetscFunctionBeginUser;
  PetscCall(ctx.CreateWall(wall_opt_, phys_, &bodies->wall));
  const double top = bodies->wall->options.y_wall + heights_.back();
  PetscCheck(top + 2 * ctx.grid->dy < ctx.grid->y_uniform, ctx.comm, kErrInput,
             "the highest sample (y = %g) is too close to the top of the uniform band", top);
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject StokesLayerCase::Parameters() const {
  JsonObject o = phys_.ToJson();
  o.Add("omega", omega_).Add("k", k_).Add("layer_thickness_1_over_k", 1.0 / k_);
  o.Add("sample_heights_above_wall", heights_);
  o.Add("wall_treatment", std::string(WallTreatmentName(wall_opt_.treatment)));
  return o;
}

PetscErrorCode StokesLayerCase::SetInitialCondition(const InitialState &init) {
  PetscFunctionBeginUser;
  // Fluid at rest in the lab frame (u' = -U_w(0) in the wall's); the wall starts at full speed.
  PetscCall(VecSet(init.u, -init.wall->FrameVelocity(0.0)));
  PetscCall(VecSet(init.v, 0));
  PetscCall(VecSet(init.p, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// x-averaged lab-frame u at the sample heights: cubic Lagrange interpolation
// in y on the u-nodes (uniform band; the lowest four rows near the bottom),
// then the average over i, plus the frame's velocity.
PetscErrorCode StokesLayerCase::SampleProfile(const RunState &run, std::vector<double> *u) const {
  PetscFunctionBeginUser;
  const StaggeredGrid &g = *run.grid;
  std::vector<double> part(heights_.size(), 0.0);
  const PetscScalar **a;
  PetscCall(DMDAVecGetArrayRead(g.da, run.fluid->u, &a));
  for (size_t m = 0; m < heights_.size(); ++m) {
    const double y = run.wall->options.y_wall + heights_[m];
    // nodes j0 .. j0 + 3 around y
    const PetscInt j0 = std::max<PetscInt>(0, (PetscInt)std::floor(y / g.dy - 0.5) - 1);
    for (int q = 0; q < 4; ++q) {
      const PetscInt j = j0 + q;
      if (j < g.ys || j >= g.ys + g.ym) continue;
      double w = 1;
      for (int r = 0; r < 4; ++r)
        if (r != q) w *= (y - g.yc[j0 + r]) / (g.yc[j] - g.yc[j0 + r]);
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) part[m] += w * PetscRealPart(a[j][i]) / g.nx;
    }
  }
  PetscCall(DMDAVecRestoreArrayRead(g.da, run.fluid->u, &a));
  u->assign(heights_.size(), 0.0);
  PetscCallMPI(MPI_Allreduce(part.data(), u->data(), (int)part.size(), MPI_DOUBLE, MPI_SUM, g.comm));
  const double du = run.wall->FrameVelocity(run.t);
  for (double &x : *u) x += du;
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> StokesLayerCase::Columns() const {
  return {"u_half_k", "u_one_k", "u_two_k", "u_exact_half_k", "u_exact_one_k", "u_exact_two_k"};
}

PetscErrorCode StokesLayerCase::ColumnValues(const RunState &run, std::vector<double> *values) {
  PetscFunctionBeginUser;
  std::vector<double> u;
  PetscCall(SampleProfile(run, &u));
  for (double x : u) values->push_back(x);
  for (double h : heights_) values->push_back(std::exp(-k_ * h) * std::cos(omega_ * run.t - k_ * h));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StokesLayerCase::AfterStep(const RunState &run) {
  PetscFunctionBeginUser;
  Sample s;
  s.t = run.t;
  PetscCall(SampleProfile(run, &s.u));
  samples_.push_back(s);
  while (samples_.size() > 2 && samples_[1].t < run.t - 1.05 * phys_.period) samples_.pop_front();
  PetscFunctionReturn(PETSC_SUCCESS);
}

void StokesLayerCase::SaveState(StateBag *bag) const {
  std::vector<double> flat;
  for (const Sample &s : samples_) {
    flat.push_back(s.t);
    flat.insert(flat.end(), s.u.begin(), s.u.end());
  }
  bag->Put("stokes.samples", flat);
}

PetscErrorCode StokesLayerCase::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  std::vector<double> flat;
  PetscCall(bag.Get(comm, "stokes.samples", &flat));
  const size_t w = 1 + heights_.size();
  samples_.clear();
  for (size_t k = 0; k + w <= flat.size(); k += w)
    samples_.push_back({flat[k], std::vector<double>(flat.begin() + k + 1, flat.begin() + k + w)});
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StokesLayerCase::AddSummary(const RunState &run, JsonObject *summary) {
  PetscFunctionBeginUser;
  JsonObject o;
  const double T = phys_.period, t1 = run.t, t0 = t1 - T;
  const bool full = !samples_.empty() && samples_.front().t <= t0 + 1e-12 && wall_opt_.buckle_height == 0;
  o.Add("analysed_period_complete", full);
  if (wall_opt_.buckle_height > 0) o.Add("note", "the exact solution holds for the flat wall only: no analysis");
  std::vector<double> amp, phase, amp_exact, phase_exact, amp_err, phase_err;
  for (size_t m = 0; m < heights_.size() && full; ++m) {
    // Trapezoidal Fourier projection over [t0, t1], the first interval clipped at t0.
    double a = 0, b = 0;
    for (size_t n = 1; n < samples_.size(); ++n) {
      double ta = samples_[n - 1].t, tb = samples_[n].t, ua = samples_[n - 1].u[m], ub = samples_[n].u[m];
      if (tb <= t0) continue;
      if (ta < t0) {
        ua += (ub - ua) * (t0 - ta) / (tb - ta);
        ta = t0;
      }
      a += 0.5 * (tb - ta) * (ua * std::cos(omega_ * ta) + ub * std::cos(omega_ * tb));
      b += 0.5 * (tb - ta) * (ua * std::sin(omega_ * ta) + ub * std::sin(omega_ * tb));
    }
    a *= 2 / T;
    b *= 2 / T;
    const double M = std::hypot(a, b), phi = std::atan2(b, a);
    const double Me = std::exp(-k_ * heights_[m]), phie = k_ * heights_[m];
    double dphi = phi - phie;
    dphi -= 2 * kPi * std::floor(dphi / (2 * kPi) + 0.5);
    amp.push_back(M);
    phase.push_back(phi);
    amp_exact.push_back(Me);
    phase_exact.push_back(phie);
    amp_err.push_back(M / Me - 1);
    phase_err.push_back(dphi);
  }
  o.Add("heights_above_wall", heights_).Add("heights_in_units_of_1_over_k", std::vector<double>{0.5, 1.0, 2.0});
  o.Add("amplitude", amp).Add("amplitude_exact", amp_exact).Add("amplitude_rel_error", amp_err);
  o.Add("phase", phase).Add("phase_exact", phase_exact).Add("phase_error", phase_err);
  summary->Add("stokes_layer", o);
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
