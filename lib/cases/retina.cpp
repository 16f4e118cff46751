#include "cases/retina.hpp"

#include <cmath>

namespace rf {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

PetscErrorCode RetinaCase::SetFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscCall(phys_.SetFromOptions(comm, true));
  PetscCall(wall_opt_.SetFromOptions(comm, true));
  PetscCall(flap_opt_.SetFromOptions(comm, 0.0, Eigen::Vector2d(0, 0)));
  angle_deg_ = std::acos(5.0 / 6.0) * 180 / kPi;
  // The tip spring's default with the constraint coupling: 2e6, the smaller of
  // the two measured (1e6 let the tip distance exceed Delta by 1.16 % in the
  // production case, 2e6 by at most 0.8 %; docs/VERIFICATION.md); the paper's
  // scheme keeps 1e6.
  spring_k_ = wall_opt_.treatment == WallTreatment::Boundary ? 2e6 : 1e6;
  PetscOptionsBegin(comm, nullptr, "Retina case: flaps, tip spring, coupling, periodic state", nullptr);
  PetscCall(PetscOptionsReal("-flap_angle_deg", "Clamping angle theta from the wall (degrees; default acos(5/6))",
                             "docs/OPTIONS.md", angle_deg_, &angle_deg_, nullptr));
  PetscCall(PetscOptionsReal("-flap_tip_gap", "Initial distance Delta between the tips (rest length of the spring)",
                             "docs/OPTIONS.md", gap_, &gap_, nullptr));
  PetscCall(PetscOptionsReal("-tip_spring_stiffness", "Stiffness k_sigma of the tip spring (0: inextensible string)",
                             "docs/OPTIONS.md", spring_k_, &spring_k_, nullptr));
  PetscCall(PetscOptionsReal("-coupling_beta1", "Feedback gain on the integrated slip (< 0)", "docs/OPTIONS.md", beta1_, &beta1_,
                             nullptr));
  PetscCall(PetscOptionsReal("-coupling_beta2", "Feedback gain on the slip (< 0)", "docs/OPTIONS.md", beta2_, &beta2_, nullptr));
  PetscCall(PetscOptionsInt("-coupling_iterations", "Iterations of the implicit fluid-side coupling force", "docs/OPTIONS.md",
                            coupling_iterations_, &coupling_iterations_, nullptr));
  PetscCall(PetscOptionsReal("-coupling_rtol", "Relative tolerance of the implicit fluid-side coupling force",
                             "docs/OPTIONS.md", coupling_rtol_, &coupling_rtol_, nullptr));
  PetscCall(PetscOptionsBool("-flap_coupling", "Couple the flaps to the flow (false: they follow their bases only)",
                             "docs/OPTIONS.md", coupling_, &coupling_, nullptr));
  PetscCall(PetscOptionsBool("-run_until_periodic", "Stop at the first periodic period (at most -periods)", "docs/OPTIONS.md",
                             until_periodic_, &until_periodic_, nullptr));
  PetscCall(PetscOptionsReal("-run_periodic_tol", "Relative change of hhat between periods that counts as periodic",
                             "docs/OPTIONS.md", periodic_tol_, &periodic_tol_, nullptr));
  PetscCall(PetscOptionsInt("-run_periodic_cycles", "Consecutive periods below -run_periodic_tol for a periodic state",
                            "docs/OPTIONS.md", periodic_cycles_, &periodic_cycles_, nullptr));
  PetscCall(PetscOptionsInt("-run_average_periods", "Periods averaged in summary.json (the first excluded)", "docs/OPTIONS.md",
                            average_periods_, &average_periods_, nullptr));
  PetscOptionsEnd();
  PetscCheck(angle_deg_ > 0 && angle_deg_ < 90, comm, kErrInput, "-flap_angle_deg must lie in (0, 90) (got %g)",
             angle_deg_);
  PetscCheck(gap_ > 0, comm, kErrInput, "-flap_tip_gap must be positive (got %g)", gap_);
  PetscCheck(spring_k_ >= 0, comm, kErrInput, "-tip_spring_stiffness must be >= 0 (got %g)", spring_k_);
  PetscCheck(beta1_ <= 0 && beta2_ < 0, comm, kErrInput,
             "the feedback gains must be negative: -coupling_beta1 %g <= 0, -coupling_beta2 %g < 0", beta1_, beta2_);
  PetscCheck(coupling_iterations_ >= 0, comm, kErrInput, "-coupling_iterations must be >= 0");
  PetscCheck(coupling_rtol_ > 0, comm, kErrInput, "-coupling_rtol must be positive");
  PetscCheck(periodic_tol_ > 0, comm, kErrInput, "-run_periodic_tol must be positive (got %g)", periodic_tol_);
  PetscCheck(periodic_cycles_ >= 1, comm, kErrInput, "-run_periodic_cycles must be >= 1 (got %" PetscInt_FMT ")",
             periodic_cycles_);
  PetscCheck(average_periods_ >= 1, comm, kErrInput, "-run_average_periods must be >= 1 (got %" PetscInt_FMT ")",
             average_periods_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RetinaCase::Build(const BuildContext &ctx, CaseBodies *bodies) {
  PetscFunctionBeginUser;
  PetscCall(ctx.CreateWall(wall_opt_, phys_, &bodies->wall));
  const Wall &w = *bodies->wall;
  const double th = angle_deg_ * kPi / 180, c = std::cos(th), s = std::sin(th);
  // With the wall as the boundary, ds about 2 dx: 31 points on the paper's
  // grid, scaled with -grid_refine unless -flap_points is given. With ds about
  // dx (60 points) a tangential force alternating from node to node is
  // invisible to the fluid (the 4-point kernel's even-odd condition) and the
  // inextensible flap takes it in its tension: the constraint solve then left
  // alternating forces of several hundred at the clamps (docs/VERIFICATION.md).
  const bool in_wall_frame = w.InWallFrame();
  const PetscInt n = (in_wall_frame && !flap_opt_.points_set)
                         ? std::max<PetscInt>(10, (PetscInt)std::lround(30 * ctx.grid->refine) + 1)
                         : flap_opt_.points;
  points_ = n;
  const double ds = 1.0 / (n - 1);
  const double xl = w.x_c - (0.5 * gap_ + c), xr = w.x_c + (0.5 * gap_ + c);
  PetscCheck(xl >= 0 && xr <= ctx.grid->lx, ctx.comm, kErrInput,
             "the flaps' clamps (x = %g and %g) lie outside the domain [0, %g]: change -flap_tip_gap, -flap_angle_deg "
             "or -buckle_center",
             xl, xr, (double)ctx.grid->lx);
  auto sys = std::make_unique<FilamentSystem>();
  sys->flaps.resize(2);
  const char *names[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    const double x0 = i == 0 ? xl : xr, dir = i == 0 ? 1.0 : -1.0;
    const Eigen::Vector2d base(x0, w.SurfaceHeight(x0, 0.0)), tau(dir * c, s);
    std::vector<double> X(2 * n);
    for (PetscInt k = 0; k < n; ++k) {
      X[2 * k] = base[0] + k * ds * tau[0];
      X[2 * k + 1] = base[1] + k * ds * tau[1];
      if (k > 0)
        PetscCheck(X[2 * k + 1] > w.SurfaceHeight(X[2 * k], 0.0), ctx.comm, kErrInput,
                   "the %s flap would start inside the buckle (its point %d at (%g, %g) lies below the wall surface "
                   "%g): lower -buckle_height or raise -flap_angle_deg",
                   names[i], (int)k, X[2 * k], X[2 * k + 1], w.SurfaceHeight(X[2 * k], 0.0));
    }
    PetscCall(sys->flaps[i].Init(ctx.comm, names[i], X, phys_.gamma, BaseCondition::Clamped, tau));
    sys->flaps[i].bending_damping = flap_opt_.bending_damping;
    // The four-level step (second order) with the constraint coupling; the
    // paper's scheme, first order in its coupling, keeps the three-level one.
    sys->flaps[i].time_order = wall_opt_.treatment == WallTreatment::Boundary ? 2 : 1;
  }
  PetscCheck(sys->flaps[0].Tip()[0] < sys->flaps[1].Tip()[0], ctx.comm, kErrInput,
             "the flaps would cross each other (tips at x = %g and %g)", sys->flaps[0].Tip()[0], sys->flaps[1].Tip()[0]);
  sys->spring.enabled = true;
  sys->spring.rest = (sys->flaps[0].Tip() - sys->flaps[1].Tip()).norm();
  sys->spring.stiffness = spring_k_;
  FlapDrive &drive = bodies->flap_drive;
  drive = FlapDrive();
  drive.fluid = coupling_;
  drive.gains.beta1 = beta1_;
  drive.gains.beta2 = beta2_;
  drive.eps = phys_.eps;
  drive.gravity = flap_opt_.gravity;
  drive.damping = flap_opt_.damping;
  drive.bases_move_with_wall = !in_wall_frame;
  drive.length_error_max = flap_opt_.length_error_max;
  drive.coupling_iterations = coupling_iterations_;
  drive.coupling_rtol = coupling_rtol_;
  bodies->flaps = std::move(sys);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The columns of periods.csv (one row per period, AfterStep), for its opening
// and its reopening on a restart.
static std::vector<std::string> PeriodColumns() {
  return {"period", "t_end", "hhat_left", "hhat_right", "hhat", "hhat_left_normalised", "hhat_right_normalised",
          "change_left", "change_right", "periodic", "flap_slip_max", "tip_excess_max", "flap_slip_mean",
          "flap_slip_rms_mean"};
}

PetscErrorCode RetinaCase::OpenOutput(const RunState &run) {
  PetscFunctionBeginUser;
  PetscCall(periods_csv_.Open(run.comm, run.output_dir + "/periods.csv", PeriodColumns()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject RetinaCase::Parameters() const {
  JsonObject o = phys_.ToJson();
  JsonObject f;
  f.Add("points", (long long)points_).Add("angle_deg", angle_deg_).Add("tip_gap", gap_);
  f.Add("tip_spring_stiffness", spring_k_).Add("coupling", (bool)coupling_);
  f.Add("beta1", beta1_).Add("beta2", beta2_).Add("run_until_periodic", (bool)until_periodic_);
  f.Add("periodic_tol", periodic_tol_);
  o.Add("flaps", f);
  return o;
}

double RetinaCase::MeanHeight(const FilamentSystem &flaps, const Wall &wall, double t, int i) {
  const Filament &f = flaps.flaps[i];
  double h = 0;
  for (PetscInt k = 0; k < f.Points(); ++k) h += f.X[2 * k + 1] - wall.SurfaceHeight(f.X[2 * k], t);
  return h / f.Points();
}

PetscInt RetinaCase::StepsPerPeriod(double dt_run) const {
  return (PetscInt)std::lround(phys_.period / dt_run);
}

PetscErrorCode RetinaCase::SetInitialCondition(const InitialState &init) {
  PetscFunctionBeginUser;
  // Fluid and flaps at rest in the lab frame; the wall starts at full speed U_w(0).
  // In the wall's frame that is u' = -U_w(0) and, but at the clamps, X_t = -U_w(0) e_x.
  const double u0 = -init.wall->FrameVelocity(0.0);
  PetscCall(VecSet(init.u, u0));
  for (Filament &f : init.flaps->flaps)
    for (PetscInt k = 1; k < f.Points(); ++k) f.V[2 * k] = u0;
  PetscCall(VecSet(init.v, 0));
  PetscCall(VecSet(init.p, 0));
  for (int i = 0; i < 2; ++i) hbar0_[i] = hbar_[i] = MeanHeight(*init.flaps, *init.wall, 0.0, i);
  period_steps_ = StepsPerPeriod(init.dt_run);
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> RetinaCase::Columns() const {
  return {"hbar_left", "hbar_right", "hbar_left_norm", "hbar_right_norm"};
}

PetscErrorCode RetinaCase::ColumnValues(const RunState &, std::vector<double> *values) {
  PetscFunctionBeginUser;
  for (int i = 0; i < 2; ++i) values->push_back(hbar_[i]);
  for (int i = 0; i < 2; ++i) values->push_back(hbar_[i] / hbar0_[i]);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RetinaCase::AfterStep(const RunState &run) {
  PetscFunctionBeginUser;
  for (int i = 0; i < 2; ++i) {
    const double h = MeanHeight(*run.flaps, *run.wall, run.t, i);
    integral_[i] += 0.5 * run.dt * (hbar_[i] + h);
    hbar_[i] = h;
  }
  const SlipReport slip = run.coupling->FlapSlip();
  period_slip_ = std::fmax(period_slip_, slip.max);
  period_slip_sum_ += slip.max;
  period_slip_rms_sum_ += slip.rms;
  period_excess_ = std::fmax(period_excess_, run.flaps->spring.last_excess);
  if (++steps_in_period_ < period_steps_) PetscFunctionReturn(PETSC_SUCCESS);
  // A period is complete.
  PeriodResult r;
  for (int i = 0; i < 2; ++i) {
    r.hhat[i] = integral_[i] / phys_.period;
    r.change[i] = periods_.empty() ? NAN : std::fabs(r.hhat[i] / periods_.back().hhat[i] - 1);
    integral_[i] = 0;
  }
  r.below = !periods_.empty() && r.change[0] < periodic_tol_ && r.change[1] < periodic_tol_;
  r.periodic = r.below;
  for (PetscInt q = 1; q < periodic_cycles_ && r.periodic; ++q)
    r.periodic = (PetscInt)periods_.size() >= q && periods_[periods_.size() - q].below;
  r.slip_max = period_slip_;
  r.excess_max = period_excess_;
  r.slip_mean = period_slip_sum_ / steps_in_period_;
  r.slip_rms_mean = period_slip_rms_sum_ / steps_in_period_;
  periods_.push_back(r);
  steps_in_period_ = 0;
  period_slip_ = period_excess_ = period_slip_sum_ = period_slip_rms_sum_ = 0;
  const double hh = 0.5 * (r.hhat[0] + r.hhat[1]);
  PetscCall(periods_csv_.Row({(double)periods_.size(), (double)run.t, r.hhat[0], r.hhat[1], hh, r.hhat[0] / hbar0_[0],
                              r.hhat[1] / hbar0_[1], r.change[0], r.change[1], r.periodic ? 1.0 : 0.0, r.slip_max,
                              r.excess_max, r.slip_mean, r.slip_rms_mean}));
  PetscCall(PetscPrintf(run.comm,
                        "period %d: hhat_left %.6f  hhat_right %.6f  (normalised %.5f, %.5f; change %.2e, %.2e)%s  "
                        "flap slip max %.2e mean %.2e rms %.2e\n",
                        (int)periods_.size(), r.hhat[0], r.hhat[1], r.hhat[0] / hbar0_[0], r.hhat[1] / hbar0_[1],
                        r.change[0], r.change[1], r.periodic ? "  periodic" : "", r.slip_max, r.slip_mean,
                        r.slip_rms_mean));
  PetscFunctionReturn(PETSC_SUCCESS);
}

void RetinaCase::Identity(std::vector<std::pair<std::string, double>> *id) const {
  const PhysicalParameters &p = phys_;
  const WallOptions &w = wall_opt_;
  *id = {{"-alpha_deg", p.alpha_deg},
         {"-saccade_duration (or -saccade_law_intercept, -saccade_law_slope)", p.duration},
         {"-eye_radius", p.eye_radius},
         {"-fluid_density", p.fluid_density},
         {"-fluid_viscosity", p.fluid_viscosity},
         {"-flap_length", p.flap_length},
         {"-flap_thickness", p.flap_thickness},
         {"-flap_density", p.flap_density},
         {"-flap_youngs_modulus", p.flap_youngs_modulus},
         {"-reynolds (given, or derived from the inputs)", p.reynolds},
         {"-flap_gamma (given, or derived from the inputs)", p.gamma},
         {"-buckle_height", w.buckle_height},
         {"-buckle_radius", w.buckle_radius},
         {"-buckle_fillet_ratio", w.fillet_ratio},
         {"-buckle_center", w.buckle_center},
         {"-wall_y", w.y_wall},
         {"-wall_spacing", w.spacing},
         {"-wall_point_min_height", w.point_min_height},
         {"-flap_points", (double)points_},
         {"-flap_angle_deg", angle_deg_},
         {"-flap_tip_gap", gap_},
         {"-tip_spring_stiffness", spring_k_},
         {"-flap_damping", flap_opt_.damping},
         {"-flap_bending_damping", flap_opt_.bending_damping},
         {"-flap_coupling", coupling_ ? 1.0 : 0.0},
         {"-coupling_beta1", beta1_},
         {"-coupling_beta2", beta2_}};
}

void RetinaCase::SaveState(StateBag *bag) const {
  bag->Put("retina.hbar", {hbar0_[0], hbar0_[1], hbar_[0], hbar_[1], integral_[0], integral_[1]});
  bag->Put("retina.counters", {(double)steps_in_period_, (double)period_steps_, period_slip_, period_excess_,
                               period_slip_sum_, period_slip_rms_sum_});
  std::vector<double> p;
  for (const PeriodResult &r : periods_)
    p.insert(p.end(), {r.hhat[0], r.hhat[1], r.change[0], r.change[1], r.below ? 1.0 : 0.0, r.periodic ? 1.0 : 0.0,
                       r.slip_max, r.excess_max, r.slip_mean, r.slip_rms_mean});
  bag->Put("retina.periods", p);
  double bytes = 0;
  (void)periods_csv_.Bytes(&bytes);
  bag->Put("retina.periods_csv_bytes", bytes);
}

PetscErrorCode RetinaCase::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  std::vector<double> h, c, p;
  PetscCall(bag.Get(comm, "retina.hbar", &h));
  PetscCall(bag.Get(comm, "retina.counters", &c));
  PetscCall(bag.Get(comm, "retina.periods", &p));
  for (int i = 0; i < 2; ++i) {
    hbar0_[i] = h[i];
    hbar_[i] = h[2 + i];
    integral_[i] = h[4 + i];
  }
  PetscCheck(c.size() == 6, comm, kErrInput,
             "-restart: the checkpoint's period statistics have %d entries, not 6 (written by another version)",
             (int)c.size());
  steps_in_period_ = (PetscInt)c[0];
  period_steps_ = (PetscInt)c[1];
  period_slip_ = c[2];
  period_excess_ = c[3];
  period_slip_sum_ = c[4];
  period_slip_rms_sum_ = c[5];
  periods_.clear();
  for (size_t k = 0; k + 10 <= p.size(); k += 10)
    periods_.push_back({{p[k], p[k + 1]}, {p[k + 2], p[k + 3]}, p[k + 4] != 0, p[k + 5] != 0, p[k + 6], p[k + 7],
                        p[k + 8], p[k + 9]});
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RetinaCase::Resume(const RunState &run) {
  PetscFunctionBeginUser;
  // A period is a whole number of steps: a restart may change -dt only where
  // a period begins, and the periods then count the new steps.
  const PetscInt steps = StepsPerPeriod(run.dt_run);
  if (steps != period_steps_) {
    PetscCheck(steps_in_period_ == 0, run.comm, kErrInput,
               "-restart: -dt %g differs from the checkpoint's (%g, %" PetscInt_FMT " steps per period) and the "
               "checkpoint lies %" PetscInt_FMT " steps into period %d; -dt may change only at a checkpoint that ends "
               "a period (use the checkpoint of the end of a period, or the run's -dt)",
               (double)run.dt_run, (double)(phys_.period / period_steps_), period_steps_, steps_in_period_,
               (int)periods_.size() + 1);
    PetscCall(PetscPrintf(run.comm, "restart: -dt %g, %" PetscInt_FMT " steps per period from period %d on (%" PetscInt_FMT
                          " before)\n", (double)run.dt_run, steps, (int)periods_.size() + 1, period_steps_));
    period_steps_ = steps;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RetinaCase::ReopenOutput(const RunState &run, const StateBag &bag) {
  PetscFunctionBeginUser;
  double bytes;
  PetscCall(bag.Get(run.comm, "retina.periods_csv_bytes", &bytes));
  PetscCall(periods_csv_.Reopen(run.comm, run.output_dir + "/periods.csv", PeriodColumns(), bytes));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RetinaCase::AddSummary(const RunState &, JsonObject *s) {
  PetscFunctionBeginUser;
  if (!periods_.empty()) {
    const PeriodResult &r = periods_.back();
    s->Add("hhat_left", r.hhat[0]).Add("hhat_right", r.hhat[1]).Add("hhat", 0.5 * (r.hhat[0] + r.hhat[1]));
    s->Add("hhat_left_normalised", r.hhat[0] / hbar0_[0]).Add("hhat_right_normalised", r.hhat[1] / hbar0_[1]);
    s->Add("hhat_normalised", 0.5 * (r.hhat[0] / hbar0_[0] + r.hhat[1] / hbar0_[1]));
    s->Add("left_right_difference", std::fabs(r.hhat[0] / r.hhat[1] - 1));
  } else {
    for (const char *k : {"hhat_left", "hhat_right", "hhat", "hhat_left_normalised", "hhat_right_normalised"})
      s->AddNull(k);
  }
  s->Add("periods", (long long)periods_.size());
  s->Add("periodic", !periods_.empty() && periods_.back().periodic);
  PetscInt first = -1;
  for (size_t k = 0; k < periods_.size(); ++k)
    if (periods_[k].periodic) {
      first = (PetscInt)k + 1;
      break;
    }
  s->Add("first_periodic_period", (long long)first);
  s->Add("periodic_tol", periodic_tol_).Add("periodic_cycles", (long long)periodic_cycles_);
  // Mean and standard deviation over the last periods (the first excluded).
  {
    const size_t n = periods_.size() > 1 ? std::min<size_t>(average_periods_, periods_.size() - 1) : 0;
    double mean[2] = {0, 0}, var[2] = {0, 0};
    for (size_t q = periods_.size() - n; q < periods_.size(); ++q)
      for (int i = 0; i < 2; ++i) mean[i] += periods_[q].hhat[i] / n;
    for (size_t q = periods_.size() - n; q < periods_.size(); ++q)
      for (int i = 0; i < 2; ++i) var[i] += std::pow(periods_[q].hhat[i] - mean[i], 2) / std::max<size_t>(1, n - 1);
    s->Add("average_periods", (long long)n);
    if (n > 0) {
      s->Add("hhat_left_mean", mean[0]).Add("hhat_right_mean", mean[1]).Add("hhat_mean", 0.5 * (mean[0] + mean[1]));
      s->Add("hhat_left_std", std::sqrt(var[0])).Add("hhat_right_std", std::sqrt(var[1]));
      s->Add("hhat_left_mean_normalised", mean[0] / hbar0_[0]).Add("hhat_right_mean_normalised", mean[1] / hbar0_[1]);
      s->Add("hhat_mean_normalised", 0.5 * (mean[0] / hbar0_[0] + mean[1] / hbar0_[1]));
    }
  }
  s->Add("hbar_left0", hbar0_[0]).Add("hbar_right0", hbar0_[1]);
  s->Add("steps_per_period", (long long)period_steps_);
  if (!periods_.empty()) {
    s->Add("flap_slip_max_last_period", periods_.back().slip_max);
    s->Add("flap_slip_mean_last_period", periods_.back().slip_mean);
    s->Add("flap_slip_rms_mean_last_period", periods_.back().slip_rms_mean);
    s->Add("tip_excess_max_last_period", periods_.back().excess_max);
  }
  std::vector<double> hl, hr;
  for (const PeriodResult &r : periods_) {
    hl.push_back(r.hhat[0]);
    hr.push_back(r.hhat[1]);
  }
  s->Add("hhat_left_history", hl).Add("hhat_right_history", hr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
