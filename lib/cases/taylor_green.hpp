// Taylor-Green vortex between free-slip walls (verification of the flow solver).
//
// Domain [0, 2 pi] x [0, pi] by default, periodic in x, free slip at y = 0 and
// y = pi; the boundary conditions hold exactly for
//     u = sin x cos y F(t),   v = -cos x sin y F(t),
//     p = (cos 2x + cos 2y) F(t)^2 / 4,   F(t) = exp(-2 t / Re),
// so the kinetic energy decays as exp(-4 t / Re) (docs/VERIFICATION.md).
// On any other domain [0, lx] x [0, ly] the same family with wavenumbers
// k = 2 pi / lx, l = pi / ly is used (so that timings can be taken on the
// retina grid):
//     u = sin(kx) cos(ly) F,  v = -(k/l) cos(kx) sin(ly) F,
//     p = [cos(2kx) + (k/l)^2 cos(2ly)] F^2 / 4,  F = exp(-(k^2 + l^2) t / Re).
#pragma once

#include "cases/case.hpp"

namespace rf {

class TaylorGreenCase : public Case {
 public:
  std::string Name() const override { return "taylor_green"; }
  // Re = 100 on the 128 x 64 grid (the 32 x 16 base refined 4 times) to
  // t = 1 at CFL 0.2 (petsc-options/taylor_green.opts).
  std::vector<OptionDefault> DefaultOptions() const override {
    return {{"-reynolds", "100"},
            {"-grid_refine", "4", {"-grid_nx", "-grid_ny_uniform"}},
            {"-t_final", "1", {"-periods"}},
            {"-run_cfl_target", "0.2", {"-dt"}},
            {"-io_field_dt", "0.25", {"-io_field_interval"}}};
  }
  void SetGridDefaults(GridSpec *spec) const override;
  PetscErrorCode SetFromOptions(MPI_Comm comm) override;
  PetscReal Reynolds() const override { return re_; }
  PetscReal DefaultFinalTime() const override { return 1.0; }
  PetscErrorCode Build(const BuildContext &ctx, CaseBodies *bodies) override;
  JsonObject Parameters() const override;
  PetscErrorCode SetInitialCondition(const InitialState &init) override;
  std::vector<std::string> Columns() const override;
  PetscErrorCode ColumnValues(const RunState &run, std::vector<double> *values) override;
  PetscErrorCode AddSummary(const RunState &run, JsonObject *summary) override;
  void SaveState(StateBag *bag) const override { bag->Put("taylor_green.ke0", ke0_); }
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag) override {
    return bag.Get(comm, "taylor_green.ke0", &ke0_);
  }

  // Errors of the velocity against the exact solution at time t.
  struct Errors {
    PetscReal u_max = 0, v_max = 0, u_l2 = 0, v_l2 = 0, p_max = 0;
  };
  PetscErrorCode ComputeErrors(const RunState &run, PetscReal t, Errors *e) const;

 private:
  PetscReal re_ = 100.0;
  PetscReal ke0_ = 0;  // discrete kinetic energy at t = 0
  PetscReal k_ = 1, l_ = 1;  // wavenumbers, from the grid
  PetscReal DecayRate() const { return (k_ * k_ + l_ * l_) / re_; }  // of the velocity
};

}  // namespace rf
