// Run control: which case, how long, which time step, what to write and where.
// Fixed option names (scripts depend on them): -case, -output_dir, -dt, -t_final,
// -max_steps. The others carry the prefixes -run_ and -io_.
#pragma once

#include <string>

#include "core/petsc_util.hpp"

namespace rf {

struct RunOptions {
  std::string case_name = "retina";
  std::string output_dir;          // default: output/<case>
  PetscReal dt = 0;                // fixed step; 0 = from the CFL target
  PetscReal cfl_target = 0;        // adaptive step: dt = cfl_target / max(|u|/dx + |v|/dy)
  PetscReal dt_max = 0;            // cap of the adaptive step (0 = 0.9 x the diffusion limit)
  PetscReal cfl_max = 1.0;         // guard: a larger CFL number stops the run
  PetscReal t_final = 0;           // 0 = not set
  PetscInt max_steps = -1;         // -1 = not set
  PetscReal periods = 0;           // run length in periods of the wall motion (0 = not set)
  PetscInt monitor_interval = 100; // steps between progress lines (0 = none)
  PetscBool strict_options = PETSC_TRUE;  // unused options are an error (false: a warning)
  PetscInt warmup_steps = 0;       // steps excluded from the timing block of summary.json
  PetscBool timing = PETSC_FALSE;  // phase timings (PETSc logging) in summary.json
  PetscInt field_interval = 0;     // steps between field snapshots (0 = none)
  PetscReal field_dt = 0;          // time between field snapshots (0 = none)
  PetscReal field_start = 0;       // no snapshots (but the initial and final ones) before this time
  PetscBool initial_fields = PETSC_TRUE;
  PetscBool final_fields = PETSC_TRUE;
  PetscInt timeseries_interval = 1;  // steps between rows of timeseries.csv
  std::string restart;             // -restart <file> | latest ("": a new run)
  PetscBool overwrite = PETSC_FALSE;       // -output_overwrite
  PetscInt checkpoint_interval = 0;        // steps between checkpoints (0: none)
  PetscReal checkpoint_minutes = 30;       // wall-clock minutes between checkpoints (0: none)
  PetscInt checkpoint_keep = 2;            // checkpoints kept
  PetscBool checkpoint_final = PETSC_TRUE; // one at the end of the run
  PetscInt checkpoint_test_abort = 0;      // test hook: die while writing this run's k-th checkpoint
  PetscInt test_fail_step = 0;             // test hook: this step's first attempt fails (a retry in halves)
  PetscInt step_retries = 3;               // a step whose coupling solve fails is halved up to this often

  // Reads -case first (it decides the default output directory), then the rest.
  PetscErrorCode Read(MPI_Comm comm, const std::string &default_case);
  // Checks the values read (every message names its option).
  PetscErrorCode Validate(MPI_Comm comm) const;
};

}  // namespace rf
