// Stokes' second problem: the flat wall alone, oscillating in its plane with
// velocity cos(omega t), omega = 2 pi / T, under fluid at rest (VALIDATION.md
// section 3). Above the wall (y' the height above it) the periodic state is
//     u(y', t) = exp(-k y') cos(omega t - k y'),   k = sqrt(omega Re / 2).
// With -wall_treatment immersed (the paper's scheme) the wall is an immersed
// boundary at y = y_w in the lab frame, y' = y - y_w, fluid at rest at t = 0.
// With -wall_treatment boundary the flow is solved in the wall's frame: the
// wall is the grid's no-slip bottom, y' = y, and the fluid at rest in the lab
// frame is u' = -U_w(0) = -1; the samples are taken back to the lab frame,
// u = u' + U_w(t).
// The flow is one-dimensional, so a narrow periodic strip serves (default
// lx = 0.1, six cells). The case records the x-averaged lab-frame u at
// y' = 0.5/k, 1/k, 2/k (cubic interpolation in y on the four nearest rows)
// every step and, at the end, fits amplitude and phase over the last full
// period by Fourier projection:
//     u ~ M cos(omega t - phi),  M e^{i phi} = (2/T) int u e^{i omega t} dt,
// and reports M / M_exact - 1 and phi - phi_exact. Re and T come from the
// physical parameters (alpha = 8 degrees: Re = 128.0, T = 2.632, k = 12.36).
// With -buckle_height > 0 (and a domain long enough for the buckle) the case
// runs the wall with its buckle alone; the exact solution then does not apply.
#pragma once

#include <deque>

#include "body/wall.hpp"
#include "cases/case.hpp"
#include "physics/parameters.hpp"

namespace rf {

class StokesLayerCase : public Case {
 public:
  std::string Name() const override { return "stokes_layer"; }
  // The 8-degree saccade's wall at dt = 2.5e-4 (petsc-options/stokes_layer.opts,
  // which chooses the immersed wall; the default is the wall as the boundary).
  std::vector<OptionDefault> DefaultOptions() const override {
    return {{"-alpha_deg", "8"}, {"-dt", "2.5e-4", {"-run_cfl_target"}}, {"-run_monitor_interval", "5000"},
            {"-io_timeseries_interval", "10"}};
  }
  void SetGridDefaults(GridSpec *spec) const override;
  PetscErrorCode SetFromOptions(MPI_Comm comm) override;
  bool HasImmersedBoundary() const override { return true; }
  PetscReal Reynolds() const override { return phys_.reynolds; }
  PetscReal DefaultFinalTime() const override { return 4 * phys_.period; }
  PetscReal Period() const override { return phys_.period; }
  PetscErrorCode Build(const BuildContext &ctx, CaseBodies *bodies) override;
  JsonObject Parameters() const override;
  PetscErrorCode SetInitialCondition(const InitialState &init) override;
  std::vector<std::string> Columns() const override;
  PetscErrorCode ColumnValues(const RunState &run, std::vector<double> *values) override;
  PetscErrorCode AfterStep(const RunState &run) override;
  PetscErrorCode AddSummary(const RunState &run, JsonObject *summary) override;
  void SaveState(StateBag *bag) const override;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag) override;

 private:
  PetscErrorCode SampleProfile(const RunState &run, std::vector<double> *u) const;
  PhysicalParameters phys_;
  WallOptions wall_opt_;
  double k_ = 0, omega_ = 0;
  std::vector<double> heights_;  // y' of the samples
  struct Sample {
    double t;
    std::vector<double> u;
  };
  std::deque<Sample> samples_;  // the last period (and a little more)
};

}  // namespace rf
