#include "run/run_options.hpp"

namespace rf {

PetscErrorCode RunOptions::Read(MPI_Comm comm, const std::string &default_case) {
  PetscFunctionBeginUser;
  char buf[PETSC_MAX_PATH_LEN];
  case_name = default_case;
  PetscOptionsBegin(comm, nullptr, "Run control", nullptr);
  PetscCall(PetscStrncpy(buf, case_name.c_str(), sizeof buf));
  PetscCall(PetscOptionsString("-case", "Set-up to run (see docs/OPTIONS.md for the list)", "docs/OPTIONS.md", buf, buf,
                               sizeof buf, nullptr));
  case_name = buf;
  output_dir = "output/" + case_name;
  PetscCall(PetscStrncpy(buf, output_dir.c_str(), sizeof buf));
  PetscCall(PetscOptionsString("-output_dir", "Directory for every output file (created after the options are checked)",
                               "docs/OPTIONS.md", buf, buf, sizeof buf, nullptr));
  output_dir = buf;
  PetscCall(PetscOptionsReal("-dt", "Fixed time step (0: adaptive, from -run_cfl_target)", "docs/OPTIONS.md", dt, &dt, nullptr));
  PetscCall(PetscOptionsReal("-t_final", "End time (0: not set)", "docs/OPTIONS.md", t_final, &t_final, nullptr));
  PetscCall(PetscOptionsInt("-max_steps", "Largest number of time steps (-1: not set)", "docs/OPTIONS.md", max_steps, &max_steps,
                            nullptr));
  PetscCall(PetscOptionsReal("-periods", "Run length in periods of the wall motion (0: not set; cases with a wall)",
                             "docs/OPTIONS.md", periods, &periods, nullptr));
  PetscCall(PetscOptionsReal("-run_cfl_target", "CFL number of the adaptive time step (used when -dt is 0)", "docs/OPTIONS.md",
                             cfl_target, &cfl_target, nullptr));
  PetscCall(PetscOptionsReal("-run_dt_max", "Largest adaptive time step (0: 0.9 x the explicit-diffusion limit)",
                             "docs/OPTIONS.md", dt_max, &dt_max, nullptr));
  PetscCall(PetscOptionsReal("-run_cfl_max", "A CFL number above this stops the run as diverging", "docs/OPTIONS.md", cfl_max,
                             &cfl_max, nullptr));
  PetscCall(PetscOptionsInt("-run_monitor_interval", "Steps between progress lines (0: none)", "docs/OPTIONS.md",
                            monitor_interval, &monitor_interval, nullptr));
  PetscCall(PetscOptionsBool("-run_strict_options", "Options that were given but never used (misspelt, or for another case) are an error (false: a warning)",
                             "docs/OPTIONS.md", strict_options, &strict_options, nullptr));
  PetscCall(PetscOptionsBool("-run_timing", "Time every phase (PETSc logging) and report it in summary.json", "docs/OPTIONS.md",
                             timing, &timing, nullptr));
  PetscCall(PetscOptionsInt("-run_step_retries",
                            "A step whose coupling solve fails is taken again in two halves, recursively, at most "
                            "this many times (0: the failure ends the run)",
                            "docs/OPTIONS.md", step_retries, &step_retries, nullptr));
  PetscCall(PetscOptionsInt("-run_test_fail_step",
                            "Test hook: the first attempt of this step fails as a coupling solve would (0: never)",
                            "docs/OPTIONS.md", test_fail_step, &test_fail_step, nullptr));
  PetscCall(PetscOptionsInt("-run_warmup_steps", "Steps excluded from the timings of summary.json", "docs/OPTIONS.md",
                            warmup_steps, &warmup_steps, nullptr));
  PetscCall(PetscOptionsInt("-io_field_interval", "Steps between HDF5 field snapshots (0: none)", "docs/OPTIONS.md",
                            field_interval, &field_interval, nullptr));
  PetscCall(PetscOptionsReal("-io_field_dt", "Time between HDF5 field snapshots (0: none)", "docs/OPTIONS.md", field_dt,
                             &field_dt, nullptr));
  PetscCall(PetscOptionsReal("-io_field_start", "No snapshots before this time (the initial and final ones excepted)",
                             "docs/OPTIONS.md", field_start, &field_start, nullptr));
  PetscCall(PetscOptionsBool("-io_initial_fields", "Write a snapshot of the initial state", "docs/OPTIONS.md", initial_fields,
                             &initial_fields, nullptr));
  PetscCall(PetscOptionsBool("-io_final_fields", "Write a snapshot of the final state", "docs/OPTIONS.md", final_fields,
                             &final_fields, nullptr));
  PetscCall(PetscOptionsInt("-io_timeseries_interval", "Steps between rows of timeseries.csv", "docs/OPTIONS.md",
                            timeseries_interval, &timeseries_interval, nullptr));
  PetscCall(PetscStrncpy(buf, restart.c_str(), sizeof buf));
  PetscCall(PetscOptionsString("-restart", "Continue from a checkpoint: a file, or 'latest' in -output_dir", "docs/OPTIONS.md",
                               buf, buf, sizeof buf, nullptr));
  restart = buf;
  PetscCall(PetscOptionsBool("-output_overwrite", "Start afresh in an -output_dir that holds a previous run", "docs/OPTIONS.md",
                             overwrite, &overwrite, nullptr));
  PetscCall(PetscOptionsInt("-io_checkpoint_interval", "Steps between checkpoints (0: none)", "docs/OPTIONS.md",
                            checkpoint_interval, &checkpoint_interval, nullptr));
  PetscCall(PetscOptionsReal("-io_checkpoint_minutes", "Wall-clock minutes between checkpoints (0: none)", "docs/OPTIONS.md",
                             checkpoint_minutes, &checkpoint_minutes, nullptr));
  PetscCall(PetscOptionsInt("-io_checkpoint_keep", "Checkpoints kept (older ones are removed)", "docs/OPTIONS.md",
                            checkpoint_keep, &checkpoint_keep, nullptr));
  PetscCall(PetscOptionsBool("-io_checkpoint_final", "Write a checkpoint at the end of the run", "docs/OPTIONS.md",
                             checkpoint_final, &checkpoint_final, nullptr));
  PetscCall(PetscOptionsInt("-io_checkpoint_test_abort",
                            "Test hook: exit (status 9) while writing this run's k-th checkpoint (0: never)", "docs/OPTIONS.md",
                            checkpoint_test_abort, &checkpoint_test_abort, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RunOptions::Validate(MPI_Comm comm) const {
  PetscFunctionBeginUser;
  PetscCheck(!output_dir.empty(), comm, kErrInput, "-output_dir must not be empty");
  PetscCheck(dt >= 0, comm, kErrInput, "-dt must be positive (or 0 for an adaptive step; got %g)", (double)dt);
  PetscCheck(cfl_target >= 0, comm, kErrInput, "-run_cfl_target must be positive (got %g)", (double)cfl_target);
  PetscCheck(dt > 0 || cfl_target > 0, comm, kErrInput,
             "no time step: give -dt (fixed step) or -run_cfl_target (adaptive step)");
  PetscCheck(dt_max >= 0, comm, kErrInput, "-run_dt_max must be positive (got %g)", (double)dt_max);
  PetscCheck(cfl_max > 0, comm, kErrInput, "-run_cfl_max must be positive (got %g)", (double)cfl_max);
  PetscCheck(t_final >= 0, comm, kErrInput, "-t_final must be positive (got %g)", (double)t_final);
  PetscCheck(periods >= 0, comm, kErrInput, "-periods must be positive (got %g)", (double)periods);
  PetscCheck(max_steps >= -1, comm, kErrInput, "-max_steps must be >= 0 (got %" PetscInt_FMT ")", max_steps);
  PetscCheck(checkpoint_interval >= 0, comm, kErrInput, "-io_checkpoint_interval must be >= 0");
  PetscCheck(checkpoint_minutes >= 0, comm, kErrInput, "-io_checkpoint_minutes must be >= 0");
  PetscCheck(checkpoint_keep >= 1, comm, kErrInput, "-io_checkpoint_keep must be >= 1");
  PetscCheck(!(overwrite && !restart.empty()), comm, kErrInput, "give -restart or -output_overwrite, not both");
  PetscCheck(warmup_steps >= 0, comm, kErrInput, "-run_warmup_steps must be >= 0");
  PetscCheck(step_retries >= 0 && step_retries <= 20, comm, kErrInput,
             "-run_step_retries must lie in [0, 20] (got %" PetscInt_FMT ")", step_retries);
  PetscCheck(monitor_interval >= 0, comm, kErrInput, "-run_monitor_interval must be >= 0");
  PetscCheck(field_interval >= 0, comm, kErrInput, "-io_field_interval must be >= 0");
  PetscCheck(field_dt >= 0, comm, kErrInput, "-io_field_dt must be >= 0");
  PetscCheck(field_start >= 0, comm, kErrInput, "-io_field_start must be >= 0");
  PetscCheck(timeseries_interval >= 1, comm, kErrInput, "-io_timeseries_interval must be >= 1 (got %" PetscInt_FMT ")",
             timeseries_interval);
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
