// PETSc log events of every phase of a time step, so that -log_view shows
// where the time goes. Registered once by RegisterLogEvents().
#pragma once

#include <petsclog.h>

namespace rf {

struct LogEvents {
  PetscLogEvent interpolate = 0;  // fluid velocity -> Lagrangian points (IB)
  PetscLogEvent flap_solve = 0;   // filament dynamics
  PetscLogEvent spread = 0;       // Lagrangian forces -> grid (IB)
  PetscLogEvent wall_forcing = 0; // direct forcing of the wall velocity
  PetscLogEvent momentum = 0;     // advection, diffusion, predictor
  PetscLogEvent poisson = 0;      // pressure Poisson solve
  PetscLogEvent projection = 0;   // divergence and velocity correction
  PetscLogEvent diagnostics = 0;  // monitors, time series
  PetscLogEvent output = 0;       // HDF5, XDMF, CSV
};

// The registered events (registers them on first call).
const LogEvents &Events();

}  // namespace rf
