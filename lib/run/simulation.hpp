// The simulation: builds every object from the options database, owns them,
// and runs the time loop (one Advance() per step, then diagnostics, guards and
// output). The order of the sub-steps of a time step lives in Advance() only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cases/case.hpp"
#include "fluid/fluid_solver.hpp"
#include "io/field_writer.hpp"
#include "io/files.hpp"
#include "run/run_options.hpp"

namespace rf {

class Simulation {
 public:
  explicit Simulation(MPI_Comm comm) : comm(comm) {}
  Simulation(const Simulation &) = delete;
  Simulation &operator=(const Simulation &) = delete;
  ~Simulation();

  // Reads every option, builds the objects, checks the set-up (unused options,
  // stability limits), then creates the output directory and writes the record
  // of the options used. Nothing is written before every check has passed.
  PetscErrorCode Setup();
  // Initial condition, time loop, final output and summary.json.
  PetscErrorCode Run();

  // -help: queries every module's options (of every case) so that PETSc lists them.
  static PetscErrorCode PrintAllOptions(MPI_Comm comm);

  MPI_Comm comm;
  RunOptions run;
  std::unique_ptr<Case> problem;
  GridSpec grid_spec;
  std::unique_ptr<StaggeredGrid> grid;  // null for structure-only cases
  std::unique_ptr<FluidSolver> fluid;   // null for structure-only cases

  // State of the time loop.
  PetscReal t = 0;
  PetscInt step = 0;
  PetscReal dt = 0;      // the last step taken
  PetscReal cfl = 0;     // CFL number of the last step
  FlowNorms norms;       // of the current velocity
  PetscReal max_div = 0; // of the current velocity

 private:
  PetscErrorCode Advance(PetscReal dt);
  PetscErrorCode ChooseTimeStep(PetscReal *dt);
  PetscErrorCode UpdateDiagnostics();
  PetscErrorCode CheckHealth();
  PetscErrorCode WriteTimeSeriesRow();
  PetscErrorCode WriteFields();
  PetscErrorCode WriteSummary(const std::string &status);
  PetscErrorCode Monitor(bool force);
  PetscErrorCode CheckUnusedOptions();
  PetscErrorCode PrintSetup();
  bool Finished() const;
  PetscReal EndTime() const;

  FieldWriter fields_;
  CsvWriter timeseries_;
  PetscLogDouble wall_start_ = 0, wall_loop_start_ = 0, wall_last_monitor_ = 0;
  PetscInt last_monitor_step_ = 0;
  PetscInt next_field_time_index_ = 1;
  PetscReal t_final_ = 0;  // effective end time (0: none)
};

}  // namespace rf
