// The simulation's output policy: the diagnostics of each step and their
// guards, timeseries.csv, the field snapshots, the progress lines
// (run/simulation.hpp; docs/OUTPUT.md).
#include "run/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "core/log_events.hpp"

namespace rf {
namespace {

std::string HumanTime(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = (long)std::lround(seconds);
  return Format("%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
}

}  // namespace

PetscErrorCode Simulation::UpdateDiagnostics() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().diagnostics, 0, 0, 0, 0));
  if (fluid) {
    PetscCall(ComputeFlowNorms(*grid, fluid->u, fluid->v, &norms));
    cfl = dt * norms.cfl_rate;  // of the computational frame's velocity (the stability limit)
    // The kinetic energy in the lab frame, u = u' + U_w e_x.
    const double du = Frame().du;
    norms.kinetic_energy += du * norms.momentum_x + 0.5 * du * du * norms.area;
  }
  PetscCall(PetscLogEventEnd(Events().diagnostics, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::CheckHealth() {
  PetscFunctionBeginUser;
  if (flaps) {
    double e = 0;
    for (const Filament &f : flaps->flaps) e = std::fmax(e, f.LengthError());
    flap_length_error_max = std::fmax(flap_length_error_max, e);
    flap_iterations_max = std::max(flap_iterations_max, flaps->last_iterations);
    PetscCheck(std::isfinite(e) && e <= flap_drive.length_error_max, comm, kErrRuntime,
               "the flaps diverged at step %" PetscInt_FMT " (t = %g): length error max |X_s.X_s - 1| = %g exceeds "
               "-flap_length_error_max %g; reduce -dt",
               step, (double)t, e, flap_drive.length_error_max);
  }
  if (fluid) {
    PetscCheck(std::isfinite(norms.kinetic_energy) && std::isfinite(norms.cfl_rate), comm, kErrRuntime,
               "the flow diverged at step %" PetscInt_FMT " (t = %g): the velocity is not finite; reduce -dt", step,
               (double)t);
    PetscCheck(cfl <= run.cfl_max, comm, kErrRuntime,
               "the flow is diverging at step %" PetscInt_FMT " (t = %g): CFL number %g exceeds -run_cfl_max %g; "
               "reduce -dt or -run_cfl_target",
               step, (double)t, (double)cfl, (double)run.cfl_max);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Slip of the wall after the projection: max |U_ib - U_wall| (velocity scale
// U = 1), for a row of timeseries.csv.
PetscErrorCode Simulation::MeasureWallSlip() {
  PetscFunctionBeginUser;
  if (!wall || step == 0) PetscFunctionReturn(PETSC_SUCCESS);
  double s;
  PetscCall(coupling->WallSlip(&s));
  wall->slip_last = s;
  wall->slip_max = std::fmax(wall->slip_max, s);
  if (t >= wall->Period()) wall->slip_max_after_first_period = std::fmax(wall->slip_max_after_first_period, s);
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<LagrangianSet> Simulation::Bodies(const std::vector<double> *fluid_at_points) const {
  std::vector<LagrangianSet> bodies;
  if (flaps) {
    PetscInt offset = 0;
    for (const Filament &f : flaps->flaps) {
      LagrangianSet b;
      b.name = "flap_" + f.name;
      b.xy = f.X;
      b.scalars.emplace_back("tension", f.NodeTension());
      b.vectors.emplace_back("velocity", f.V);
      b.vectors.emplace_back("force", f.F);
      if (flap_drive.fluid && fluid)
        b.vectors.emplace_back("fluid_velocity",
                               fluid_at_points ? std::vector<double>(fluid_at_points->begin() + 2 * offset,
                                                                     fluid_at_points->begin() + 2 * (offset + f.Points()))
                                               : f.U_ib);
      offset += f.Points();
      bodies.push_back(b);
    }
  }
  if (wall) {
    LagrangianSet w;
    w.name = "wall";
    wall->Positions(t, &w.xy);
    w.vectors.emplace_back("force", coupling->WallForce());
    bodies.push_back(w);
  }
  return bodies;
}

PetscErrorCode Simulation::WriteTimeSeriesRow() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().diagnostics, 0, 0, 0, 0));
  std::vector<double> row = {(double)t, (double)step, (double)dt};
  if (fluid) {
    PetscCall(fluid->MaxDivergence(&max_div));
    row.insert(row.end(), {(double)cfl, (double)norms.kinetic_energy, (double)max_div,
                           (double)fluid->pressure.last_iterations});
  }
  if (flaps) {
    double e = 0;
    const double xshift = Frame().dx;  // tips in the lab frame
    for (const Filament &f : flaps->flaps) {
      row.push_back(f.Tip()[0] + xshift);
      row.push_back(f.Tip()[1]);
      e = std::fmax(e, f.LengthError());
    }
    row.push_back(e);
    if (flap_drive.fluid && fluid) {
      const SlipReport slip = coupling->FlapSlip();
      row.push_back(slip.max);
      row.push_back(slip.tip);
      row.push_back(slip.rms);
      row.push_back((double)slip.body);
      row.push_back(slip.s);
    }
    if (flaps->spring.enabled) {
      row.push_back(flaps->TipDistance() / flaps->spring.rest);
      row.push_back(flaps->spring.lambda);
    }
  }
  if (wall) {
    PetscCall(MeasureWallSlip());
    row.push_back(wall->Displacement(t));
    row.push_back(wall->Velocity(t));
    row.push_back(wall->slip_last);
  }
  if (coupling) coupling->ColumnValues(&row);
  PetscCall(problem->ColumnValues(State(), &row));
  PetscCall(timeseries_.Row(row));
  PetscCall(PetscLogEventEnd(Events().diagnostics, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

FrameShift Simulation::Frame() const {
  FrameShift f;
  if (wall) {
    f.dx = wall->FrameShift(t);
    f.du = wall->FrameVelocity(t);
  }
  return f;
}

PetscErrorCode Simulation::WriteFields() {
  PetscFunctionBeginUser;
  // The flaps' fluid_velocity of the snapshot: u at their points now, the
  // time of the snapshot's X and velocity (U_ib of the step is u^n at X^n,
  // one step earlier). The same J u the next step's slip is measured with.
  std::vector<double> U;
  const bool coupled = flaps && fluid && flap_drive.fluid;
  if (coupled) {
    std::vector<double> xy;
    FlapPositions(*flaps, &xy);
    PetscCall(snapshot_transfer_.SetPoints(xy, FlapGroups(*flaps)));
    PetscCall(snapshot_transfer_.Interpolate(fluid->u, fluid->v, &U));
  }
  PetscCall(fields_.Write(step, t, fluid.get(), Bodies(coupled ? &U : nullptr), Frame()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::Monitor(bool force) {
  PetscFunctionBeginUser;
  if (run.monitor_interval <= 0) PetscFunctionReturn(PETSC_SUCCESS);
  if (!force && step % run.monitor_interval != 0) PetscFunctionReturn(PETSC_SUCCESS);
  if (step == last_monitor_step_) PetscFunctionReturn(PETSC_SUCCESS);
  const PetscLogDouble now = MPI_Wtime();
  const double ms = 1e3 * (now - wall_last_monitor_) / (double)(step - last_monitor_step_);
  double remaining = INFINITY;
  if (run.max_steps >= 0) remaining = (double)(run.max_steps - step);
  if (t_final_ > 0 && dt > 0) remaining = PetscMin(remaining, (double)((t_final_ - t) / dt));
  std::string extra;
  if (flaps) {
    double e = 0;
    for (const Filament &f : flaps->flaps) e = std::fmax(e, f.LengthError());
    extra = Format("  |Xs|-1 %.1e", e);
    if (flap_drive.fluid && fluid) extra += Format("  slip %.2e", coupling->FlapSlip().max);
  }
  PetscCall(PetscPrintf(comm,
                        "step %7" PetscInt_FMT "  t %10.5f  dt %.3e  CFL %.4f  KE %.6e  KSP %3" PetscInt_FMT
                        "%s  %7.3f ms/step  ETA %s\n",
                        step, (double)t, (double)dt, (double)cfl, (double)norms.kinetic_energy,
                        fluid ? fluid->pressure.last_iterations : 0, extra.c_str(), ms,
                        HumanTime(remaining * ms * 1e-3).c_str()));
  wall_last_monitor_ = now;
  last_monitor_step_ = step;
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
