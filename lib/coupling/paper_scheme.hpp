// The paper's coupling (Kheirandish et al. 2022; MODEL.md sections 3 and 6):
// the whole eye wall an immersed boundary in the lab frame, held to its
// velocity by direct forcing (ib/direct_forcing.hpp), and the flaps coupled
// to the flow by Goldstein feedback (ib/feedback.hpp), implicit on both sides.
// One step from t^n to t^{n+1} = t^n + dt:
//   BeforePredictor   the flaps: u^n interpolated at X^n (U_ib, the slip
//                     |U_ib - X_t^n| reported), then their step to t^{n+1}
//                     with the feedback forces -F: the integral term
//                     -beta1 I^n explicit, the slip term a relaxation at the
//                     rate -beta2 towards U_ib (StepFlaps);
//   (the momentum predictor u*, Simulation)
//   AfterPredictor    the flaps' force on the fluid, implicit in its velocity,
//                         G = eps [beta1 I^n + beta2 (J u** - V^{n+1})],
//                         u** = u* + dt S G
//                     (ib/penalty_forcing.hpp, spread from X^n with the
//                     interpolation's weights, so adjoint), F = G / eps, and
//                     I^{n+1} = I^n + dt (J u** - V^{n+1}); the wall moved to
//                     t^{n+1} and its velocity imposed on u** by direct
//                     forcing; the projection (fluid/fluid_solver.hpp).
// On return of AfterPredictor (u, v, p) is the flow at t^{n+1} and the flaps
// are committed there. A wall without flaps (stokes_layer), flaps without the
// feedback (-flap_coupling false: they follow their bases) and a flow
// without bodies (taylor_green) take the same steps without the missing parts.
#pragma once

#include <vector>

#include "coupling/coupling.hpp"
#include "ib/direct_forcing.hpp"
#include "ib/penalty_forcing.hpp"
#include "ib/transfer.hpp"

namespace rf {

class PaperCoupling : public Coupling {
 public:
  const char *Name() const override { return "paper"; }
  PetscErrorCode Setup(const CouplingTargets &targets) override;
  PetscErrorCode BeforePredictor(double t, double h) override;
  PetscErrorCode AfterPredictor(double t, double h) override;

  SlipReport FlapSlip() const override { return flap_slip_; }
  // max |J u^{n+1} - U_wall| over the wall's points at t^{n+1} (those of the last step).
  PetscErrorCode WallSlip(double *slip) override;
  const std::vector<double> &WallForce() const override { return wall_->force; }

  // wall: forcing_residual_last; flaps (with the feedback): beta1, beta2, eps,
  // slip_max (over the steps after the first), slip_last.
  void AddSummary(JsonObject *wall, JsonObject *flaps) const override;
  void SaveState(StateBag *bag) const override;
  // Also sets the flaps' transfer weights at their restored points.
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag) override;

 private:
  bool Coupled() const { return flaps_ && drive_->fluid; }
  // The wall's direct forcing of its velocity at t^{n+1} on u* (its points set
  // by AfterPredictor); the force per unit length into wall->force.
  PetscErrorCode ForceWall(double h);

  MPI_Comm comm_ = MPI_COMM_NULL;
  FluidSolver *fluid_ = nullptr;
  Wall *wall_ = nullptr;
  FilamentSystem *flaps_ = nullptr;
  const FlapDrive *drive_ = nullptr;

  // The wall: its transfer at its points of t^{n+1}, its direct forcing, its
  // target velocity there (U_wall, 0) and the forcing's last residual.
  IBTransfer wall_transfer_;
  DirectForcing wall_forcing_;
  std::vector<double> wall_xy_, wall_target_, wall_U_;
  double wall_residual_ = 0;

  // The flaps (all flaps' points concatenated, 2 values per point): their
  // transfer at X^n, the fluid-side forcing, the initial bases, the Lagrangian
  // weights; U = J u^n, V = X_t^{n+1}, G and W = J u** of the forcing.
  IBTransfer flap_transfer_;
  PenaltyForcing flap_forcing_;
  std::vector<PointGroup> flap_groups_;
  std::vector<Eigen::Vector2d> flap_bases0_;
  std::vector<std::vector<double>> flap_ds_;
  std::vector<double> flap_dsall_, flap_xy_, flap_U_, flap_V_, flap_I_, flap_G_, flap_W_;
  SlipReport flap_slip_;       // of the last step, measured at its start
  double flap_slip_max_ = 0;   // of flap_slip_.max over the steps after the first
};

}  // namespace rf
