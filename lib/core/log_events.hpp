// PETSc log events of every phase of a time step, so that -log_view shows
// where the time goes. Registered once by RegisterLogEvents().
#pragma once

#include <petsclog.h>

#include <vector>

namespace rf {

struct LogEvents {
  PetscLogEvent interpolate = 0;  // fluid velocity -> Lagrangian points (IB)
  PetscLogEvent flap_solve = 0;   // filament dynamics
  PetscLogEvent spread = 0;       // Lagrangian forces -> grid (IB)
  PetscLogEvent wall_forcing = 0; // direct forcing of the wall velocity
  PetscLogEvent flap_forcing = 0; // the flaps' implicit force on the fluid
  PetscLogEvent constraint = 0;   // the constraint coupling's Lagrangian algebra: its preconditioner, the flaps' response
  PetscLogEvent constraint_fields = 0;  // the constraint coupling's fields: spread lambda, project it (an exact Poisson solve), interpolate
  PetscLogEvent momentum = 0;     // advection, diffusion, predictor
  PetscLogEvent poisson = 0;      // pressure Poisson solve
  PetscLogEvent projection = 0;   // divergence and velocity correction
  PetscLogEvent diagnostics = 0;  // monitors, time series
  PetscLogEvent output = 0;       // HDF5, XDMF, CSV
  PetscLogEvent step_start = 0;   // the state a retried step starts from, kept (and restored)
  PetscLogStage timed = 0;        // the steps after -run_warmup_steps
};

// The top-level phases of a step (they do not nest; interpolation and spreading
// are nested in flap_solve, flap_forcing, wall_forcing and diagnostics).
struct Phase {
  const char *name;
  PetscLogEvent event;
};
std::vector<Phase> TopLevelPhases();

// The registered events (registers them on first call).
const LogEvents &Events();

}  // namespace rf
