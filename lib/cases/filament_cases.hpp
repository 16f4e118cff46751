// Structure-only verification cases (no flow; VALIDATION.md section 4).
//
// cantilever: one flap clamped horizontally at the origin, started in its first
//   mode shape with a small tip deflection; unit inertia, stiffness gamma: the
//   first natural angular frequency is omega_1 = 1.8751^2 sqrt(gamma) (0.799 for
//   gamma = 0.0516). With -gravity 0,-q and -flap_damping it settles to the static
//   deflection q / (8 gamma) under a uniform load. The case measures the period
//   from the upward zero crossings of the tip's deflection about its final mean.
// hanging_chain: one flap hinged at the origin, gamma <= 1e-3, gravity (0, -g),
//   started straight at 0.1 pi from the vertical: the first-mode period of the
//   linear chain is 4 pi / (2.4048 sqrt(g)) = 1.652 for g = 10 (Huang et al.
//   2007's swinging filament). Measured from the zero crossings of the x of the
//   centre of mass (the straight start also excites higher modes, which the tip
//   shows as strongly as the first).
#pragma once

#include <vector>

#include "cases/case.hpp"
#include "cases/flap_options.hpp"

namespace rf {

class FilamentCase : public Case {
 public:
  explicit FilamentCase(bool chain) : chain_(chain) {}
  std::string Name() const override { return chain_ ? "hanging_chain" : "cantilever"; }
  // petsc-options/cantilever.opts and hanging_chain.opts: 120 points.
  std::vector<OptionDefault> DefaultOptions() const override {
    if (chain_)
      return {{"-flap_gamma", "1e-3"}, {"-gravity", "0,-10"}, {"-chain_angle_deg", "18"}, {"-flap_points", "120"},
              {"-dt", "0.001", {"-run_cfl_target"}},        {"-run_monitor_interval", "5000"}};
    return {{"-flap_gamma", "0.0516"}, {"-flap_points", "120"}, {"-cantilever_deflection", "0.01"}, {"-dt", "0.002", {"-run_cfl_target"}},
            {"-run_monitor_interval", "5000"}};
  }
  PetscErrorCode SetFromOptions(MPI_Comm comm) override;
  bool HasFluid() const override { return false; }
  PetscReal Reynolds() const override { return 0; }
  PetscReal DefaultFinalTime() const override { return 5 * ExactPeriod(); }
  PetscErrorCode Build(const BuildContext &ctx, CaseBodies *bodies) override;
  JsonObject Parameters() const override;
  PetscErrorCode SetInitialCondition(const InitialState &) override { return PETSC_SUCCESS; }
  PetscErrorCode AfterStep(const RunState &run) override;
  PetscErrorCode AddSummary(const RunState &run, JsonObject *summary) override;
  void SaveState(StateBag *bag) const override {
    bag->Put("filament_case.t", t_);
    bag->Put("filament_case.signal", signal_);
  }
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag) override {
    PetscFunctionBeginUser;
    PetscCall(bag.Get(comm, "filament_case.t", &t_));
    PetscCall(bag.Get(comm, "filament_case.signal", &signal_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  double ExactPeriod() const;

 private:
  bool chain_;
  FlapOptions opt_;
  double deflection_ = 0.01;    // cantilever: initial tip deflection
  double angle_deg_ = 18.0;     // chain: initial angle from the vertical
  std::vector<double> t_, signal_;  // the tip's y (cantilever) or the centre of mass's x (chain)
};

}  // namespace rf
