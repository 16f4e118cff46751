// The retina problem (Kheirandish et al. 2022; MODEL.md): two inextensible
// flaps clamped at angle theta to the eye wall, which oscillates in its plane
// as X_p = A sin(2 pi t / T), over a scleral buckle of height H; their tips
// joined by a spring that acts only when stretched; fluid at rest at t = 0.
//
// Geometry (MODEL.md section 5): the left flap is clamped at x_c - (Delta/2 +
// cos theta), the right one at x_c + (Delta/2 + cos theta), on the wall surface,
// rising towards each other at angle theta; the tips start Delta apart.
//
// Diagnostics (paper Eqs. 6-7): h_n = Y_n - y_wall(X_n, t) (the wall beneath,
// moving with it), hbar_i(t) = mean_n h_n, hbar_i0 = hbar_i(0); per completed
// period hhat_i = (1/T) int hbar_i dt (trapezoidal over the period's steps: the
// step is adjusted to a whole number per period), hhat = (hhat_L + hhat_R) / 2.
// The state counts as periodic when both hhat_i changed by less than
// -run_periodic_tol (relative) from the previous period in each of the last
// -run_periodic_cycles periods; -run_until_periodic stops the run there (with
// -periods as the maximum). A single period below the tolerance can be chance:
// the flaps' dynamics leave period-to-period changes of a few percent.
// summary.json also gives the mean and standard deviation of hhat over the
// last -run_average_periods periods (the first period excluded).
#pragma once

#include "body/wall.hpp"
#include "cases/case.hpp"
#include "cases/flap_options.hpp"
#include "io/files.hpp"
#include "physics/parameters.hpp"

namespace rf {

class RetinaCase : public Case {
 public:
  std::string Name() const override { return "retina"; }
  // The paper's production case, H = L/12 and alpha = 8 deg, on the paper's
  // grid (the GridSpec defaults) with Table 1's parameters (petsc-options/
  // retina_common.opts states the same), 15 periods or until periodic.
  std::vector<OptionDefault> DefaultOptions() const override {
    return {{"-alpha_deg", "8"},
            {"-buckle_height", "0.08333333333333333"},
            {"-flap_density", "1300"},
            {"-flap_length", "2.0e-3"},
            {"-flap_thickness", "120e-6"},
            {"-flap_youngs_modulus", "240"},
            {"-fluid_density", "1000"},
            {"-fluid_viscosity", "1.065e-3"},
            {"-eye_radius", "0.012"},
            {"-saccade_law_intercept", "0.021"},
            {"-saccade_law_slope", "0.0022"},
            {"-flap_tip_gap", "0.3333333333333333"},
            {"-dt", "5.2e-4", {"-run_cfl_target"}},
            {"-periods", "15", {"-t_final"}},
            {"-run_until_periodic", "true"},
            {"-run_periodic_tol", "0.01"},
            {"-run_periodic_cycles", "2"},
            {"-run_average_periods", "4"},
            {"-io_timeseries_interval", "10"},
            {"-run_monitor_interval", "2000"}};
  }
  PetscErrorCode SetFromOptions(MPI_Comm comm) override;
  // The wall as the boundary: the grid's bottom is the no-slip wall.
  void SetGridDefaults(GridSpec *spec) const override {
    spec->no_slip_bottom = wall_opt_.treatment == WallTreatment::Boundary;
  }
  bool HasImmersedBoundary() const override { return true; }
  PetscReal Reynolds() const override { return phys_.reynolds; }
  PetscReal Period() const override { return phys_.period; }
  PetscReal DefaultFinalTime() const override { return 15 * phys_.period; }
  // Derived from the history and this run's options, so that a run that
  // stopped at its periodic state continues when extended without
  // -run_until_periodic.
  bool RequestsStop() const override { return until_periodic_ && !periods_.empty() && periods_.back().periodic; }
  PetscErrorCode Build(const BuildContext &ctx, CaseBodies *bodies) override;
  PetscErrorCode OpenOutput(const RunState &run) override;
  JsonObject Parameters() const override;
  PetscErrorCode SetInitialCondition(const InitialState &init) override;
  std::vector<std::string> Columns() const override;
  PetscErrorCode ColumnValues(const RunState &run, std::vector<double> *values) override;
  PetscErrorCode AfterStep(const RunState &run) override;
  PetscErrorCode AddSummary(const RunState &run, JsonObject *summary) override;
  void Identity(std::vector<std::pair<std::string, double>> *id) const override;
  void SaveState(StateBag *bag) const override;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag) override;
  PetscErrorCode Resume(const RunState &run) override;
  PetscErrorCode ReopenOutput(const RunState &run, const StateBag &bag) override;

  // Mean height of flap i above the wall beneath it at time t.
  static double MeanHeight(const FilamentSystem &flaps, const Wall &wall, double t, int i);
  // Steps per period at the run's step dt_run (adjusted by the simulation to T / n).
  PetscInt StepsPerPeriod(double dt_run) const;

 private:
  PhysicalParameters phys_;
  WallOptions wall_opt_;
  FlapOptions flap_opt_;
  PetscInt points_ = 0;         // per flap, as built
  double angle_deg_ = 0;        // theta (default acos(5/6))
  double gap_ = 1.0 / 3;        // Delta
  double spring_k_ = 1e6;
  double beta1_ = -1e6, beta2_ = -3e4;
  PetscInt coupling_iterations_ = 6;
  double coupling_rtol_ = 1e-3;
  PetscBool coupling_ = PETSC_TRUE;
  PetscBool until_periodic_ = PETSC_FALSE;
  double periodic_tol_ = 0.01;
  PetscInt periodic_cycles_ = 2;   // consecutive periods below the tolerance
  PetscInt average_periods_ = 4;   // periods averaged in the summary (the first excluded)

  // Diagnostics state.
  double hbar0_[2] = {0, 0}, hbar_[2] = {0, 0};
  double integral_[2] = {0, 0};
  PetscInt steps_in_period_ = 0, period_steps_ = 0;
  struct PeriodResult {
    double hhat[2];
    double change[2];  // relative to the previous period (NaN for the first)
    bool below;     // both changes below the tolerance
    bool periodic;  // below for -run_periodic_cycles periods in a row
    double slip_max, excess_max;
    double slip_mean = 0, slip_rms_mean = 0;  // time means of the step's max and RMS slip
  };
  std::vector<PeriodResult> periods_;
  double period_slip_ = 0, period_excess_ = 0;
  double period_slip_sum_ = 0, period_slip_rms_sum_ = 0;  // sums over the period's steps
  CsvWriter periods_csv_;
};

}  // namespace rf
