#include "coupling/paper_scheme.hpp"

#include <cmath>

namespace rf {

PetscErrorCode PaperCoupling::Setup(const CouplingTargets &targets) {
  PetscFunctionBeginUser;
  comm_ = targets.comm;
  fluid_ = targets.fluid;
  wall_ = targets.wall;
  flaps_ = targets.flaps;
  drive_ = targets.drive;
  if (wall_) {
    PetscCall(wall_transfer_.Create(*targets.grid, targets.kernel));
    PetscCall(wall_forcing_.Create(*targets.grid));
    wall_->Positions(0.0, &wall_xy_);
    PetscCall(wall_transfer_.SetPoints(wall_xy_, {{"wall", 0, wall_->Points()}}));
  }
  if (flaps_) {
    flap_groups_ = FlapGroups(*flaps_);
    for (const Filament &f : flaps_->flaps) {
      flap_bases0_.push_back(f.Node(f.X, 0));
      flap_ds_.push_back(f.Weights());
      flap_dsall_.insert(flap_dsall_.end(), flap_ds_.back().begin(), flap_ds_.back().end());
    }
  }
  if (Coupled()) {
    PetscCall(flap_transfer_.Create(*targets.grid, targets.kernel));
    FlapPositions(*flaps_, &flap_xy_);
    PetscCall(flap_transfer_.SetPoints(flap_xy_, flap_groups_));  // checks the kernel's support at t = 0
    PetscCall(flap_forcing_.Create(*targets.grid));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The flaps' sub-step: u^n at their points X^n (one Allreduce), its slip
// against X_t^n, then every flap to t^{n+1} with the feedback forces relaxing
// towards that velocity.
PetscErrorCode PaperCoupling::BeforePredictor(double t, double h) {
  PetscFunctionBeginUser;
  if (!flaps_) PetscFunctionReturn(PETSC_SUCCESS);
  std::vector<double> a;
  double rate = 0;
  if (Coupled()) {
    FlapPositions(*flaps_, &flap_xy_);
    PetscCall(flap_transfer_.SetPoints(flap_xy_, flap_groups_));
    PetscCall(flap_transfer_.Interpolate(fluid_->u, fluid_->v, &flap_U_));
    SlipStats slip;
    PetscInt offset = 0;
    for (size_t i = 0; i < flaps_->flaps.size(); ++i) {
      Filament &f = flaps_->flaps[i];
      const PetscInt n = f.Points();
      std::copy(flap_U_.begin() + 2 * offset, flap_U_.begin() + 2 * (offset + n), f.U_ib.begin());
      slip.Add(f.U_ib.data(), f.V, flap_ds_[i]);
      offset += n;
    }
    flap_slip_ = {slip.max, slip.Rms(), slip.tip, slip.max_body, slip.max_s};
    if (t > 0) flap_slip_max_ = std::fmax(flap_slip_max_, flap_slip_.max);  // not the impulsive start
    // The feedback's accelerations on the flaps: -beta1 I^n explicit, the
    // slip term implicit at the rate -beta2 towards U_ib.
    for (const Filament &f : flaps_->flaps)
      for (PetscInt k = 0; k < 2 * f.Points(); ++k) a.push_back(-drive_->gains.beta1 * f.feedback_integral[k]);
    rate = -drive_->gains.beta2;
  }
  const double shift = (wall_ && drive_->bases_move_with_wall) ? wall_->Displacement(t + h) : 0.0;
  PetscCall(StepFlaps(comm_, *drive_, flap_bases0_, shift, h, a, rate, Coupled() ? flap_U_ : std::vector<double>(),
                      flaps_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// After the predictor: the flaps' force on the fluid for their velocity
// V^{n+1} (u* += dt S G), F = G / eps and I += dt (J u** - V^{n+1}); the wall
// at t^{n+1}, its direct forcing; the projection.
PetscErrorCode PaperCoupling::AfterPredictor(double t, double h) {
  PetscFunctionBeginUser;
  if (wall_) {
    const PetscInt n = wall_->Points();
    wall_->Positions(t + h, &wall_xy_);
    PetscCall(wall_transfer_.SetPoints(wall_xy_, {{"wall", 0, n}}));
    wall_target_.assign(2 * n, 0.0);
    const double uw = wall_->PointVelocity(t + h);  // in the computational frame
    for (PetscInt k = 0; k < n; ++k) wall_target_[2 * k] = uw;
  }
  if (Coupled()) {
    flap_V_.clear();
    flap_I_.clear();
    for (const Filament &f : flaps_->flaps) {
      flap_V_.insert(flap_V_.end(), f.V.begin(), f.V.end());
      flap_I_.insert(flap_I_.end(), f.feedback_integral.begin(), f.feedback_integral.end());
    }
    const FlapDrive &d = *drive_;
    PetscCall(flap_forcing_.Apply(flap_transfer_, flap_dsall_, flap_V_, flap_I_, d.eps, d.gains.beta1, d.gains.beta2,
                                  h, d.coupling_iterations, d.coupling_rtol, fluid_->u_star, fluid_->v_star, &flap_G_,
                                  &flap_W_));
    PetscInt offset = 0;
    for (Filament &f : flaps_->flaps) {
      for (PetscInt m = 0; m < 2 * f.Points(); ++m) {
        const PetscInt i = 2 * offset + m;
        f.F[m] = flap_G_[i] / d.eps;
        f.feedback_integral[m] += h * (flap_W_[i] - flap_V_[i]);
      }
      offset += f.Points();
    }
  }
  if (wall_) PetscCall(ForceWall(h));
  PetscCall(fluid_->Project(h));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PaperCoupling::ForceWall(double h) {
  PetscFunctionBeginUser;
  PetscCall(wall_forcing_.Apply(wall_transfer_, 0, wall_->Points(), wall_->ds, wall_target_, h,
                                wall_->options.forcing_iterations, fluid_->u_star, fluid_->v_star, &wall_->force,
                                &wall_residual_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PaperCoupling::WallSlip(double *slip) {
  PetscFunctionBeginUser;
  PetscCall(wall_transfer_.Interpolate(fluid_->u, fluid_->v, &wall_U_));
  double s = 0;
  for (size_t m = 0; m < wall_U_.size(); ++m) s = std::fmax(s, std::fabs(wall_U_[m] - wall_target_[m]));
  *slip = s;
  PetscFunctionReturn(PETSC_SUCCESS);
}

void PaperCoupling::AddSummary(JsonObject *wall, JsonObject *flaps) const {
  if (wall) wall->Add("forcing_residual_last", wall_residual_);
  if (flaps && Coupled()) {
    flaps->Add("beta1", drive_->gains.beta1).Add("beta2", drive_->gains.beta2).Add("eps", drive_->eps);
    flaps->Add("slip_max", flap_slip_max_).Add("slip_last", flap_slip_.max);
  }
}

void PaperCoupling::SaveState(StateBag *bag) const {
  bag->Put("paper_coupling.stats", {flap_slip_.max, flap_slip_max_, wall_residual_});
}

PetscErrorCode PaperCoupling::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  std::vector<double> s;
  PetscCall(bag.Get(comm, "paper_coupling.stats", &s));
  flap_slip_.max = s[0];
  flap_slip_max_ = s[1];
  wall_residual_ = s[2];
  if (Coupled()) {
    FlapPositions(*flaps_, &flap_xy_);
    PetscCall(flap_transfer_.SetPoints(flap_xy_, flap_groups_));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
