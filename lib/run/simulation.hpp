// The simulation: builds every object from the options database, owns them,
// and runs the time loop (one Advance() per step, then diagnostics, guards and
// output). The order of the sub-steps of a time step lives in Advance() and
// the coupling it calls (coupling/coupling.hpp), chosen once in Setup().
// Its members are defined by concern: the time loop in run/simulation.cpp,
// the set-up in run/setup.cpp, the output policy in run/output.cpp, the
// summary in run/summary.cpp, checkpoints and restarts in
// run/checkpointing.cpp. The case's bodies come from Case::Build (one way:
// the case never sees the Simulation; cases/case.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "body/wall.hpp"
#include "cases/case.hpp"
#include "coupling/coupling.hpp"
#include "fluid/fluid_solver.hpp"
#include "ib/transfer.hpp"
#include "io/field_writer.hpp"
#include "io/files.hpp"
#include "io/probes.hpp"
#include "run/run_options.hpp"
#include "structure/filament_system.hpp"

namespace rf {

class Simulation {
 public:
  explicit Simulation(MPI_Comm comm) : comm(comm) {}
  Simulation(const Simulation &) = delete;
  Simulation &operator=(const Simulation &) = delete;
  ~Simulation();
  bool HasFlaps() const { return flaps != nullptr; }
  // Whether the run stopped on a signal after writing a checkpoint (exit status 3).
  bool Interrupted() const { return interrupted_; }

  // Reads every option, builds the objects, checks the set-up (unused options,
  // stability limits), then creates the output directory and writes the record
  // of the options used. Nothing is written before every check has passed.
  PetscErrorCode Setup();
  // Initial condition, time loop, final output and summary.json.
  PetscErrorCode Run();

  // -help: queries every module's options (of every case) so that PETSc lists them.
  static PetscErrorCode PrintAllOptions(MPI_Comm comm);

 private:
  // Everything the run owns; a case sees it through State() only.
  MPI_Comm comm;
  RunOptions run;
  std::unique_ptr<Case> problem;
  GridSpec grid_spec;
  std::unique_ptr<StaggeredGrid> grid;  // null for structure-only cases
  std::unique_ptr<FluidSolver> fluid;   // null for structure-only cases
  DeltaKernel kernel;                   // -ib_kernel
  std::unique_ptr<Wall> wall;           // the eye wall, when the case has one
  Probes probes;                        // -probes
  std::unique_ptr<FilamentSystem> flaps;  // the retinal flaps (filaments), when the case has them
  FlapDrive flap_drive;
  // The coupling of the flow and the bodies (-wall_treatment); null for
  // structure-only cases. It reports the flaps' and the wall's slip.
  std::unique_ptr<Coupling> coupling;
  double flap_length_error_max = 0;
  PetscInt flap_iterations_max = 0;  // of the flaps' constraint projection, over the steps

  // State of the time loop.
  PetscReal t = 0;
  PetscInt step = 0;
  PetscReal dt = 0;      // the last step taken
  PetscReal cfl = 0;     // CFL number of the last step
  FlowNorms norms;       // of the current velocity
  PetscReal max_div = 0; // of the current velocity

  // Takes the case's bodies (Case::Build); the flaps' bases are the first
  // nodes of their initial positions.
  PetscErrorCode InstallBodies(CaseBodies bodies);
  // The run as the case's hooks see it (Case: RunState).
  RunState State() const;
  PetscErrorCode Advance(PetscReal dt);           // a case with a flow
  PetscErrorCode StepFlow(PetscReal t0, PetscReal dt);  // one step of it (Advance: the start-up's sub-steps)
  // StepFlow, retried: a step whose coupling solve fails (Coupling::Failure)
  // restarts from its start and is taken as two halves, recursively, down to
  // dt / 2^-run_step_retries; depth: the halvings so far.
  PetscErrorCode StepFlowRetried(PetscReal t0, PetscReal dt, PetscInt depth);
  // The state a step starts from, kept in memory for a retry (per depth).
  struct StepStart {
    std::vector<Vec> vecs;  // the fluid's checkpoint vectors
    StateBag bag;           // the fluid's scalars, the bodies', the coupling's step state
  };
  std::vector<StepStart> step_starts_;
  long long step_halvings_ = 0;  // steps taken again as two halves
  PetscErrorCode SaveStepStart(PetscInt depth);
  PetscErrorCode RestoreStepStart(PetscInt depth);
  PetscErrorCode AdvanceStructure(PetscReal dt);  // a case without one
  PetscErrorCode ChooseTimeStep(PetscReal *dt);
  PetscErrorCode UpdateDiagnostics();
  PetscErrorCode CheckHealth();
  PetscErrorCode WriteTimeSeriesRow();
  PetscErrorCode WriteFields();
  // The computational frame at t relative to the lab frame (output is in the lab frame).
  FrameShift Frame() const;
  PetscErrorCode WriteSummary(const std::string &status);
  PetscErrorCode Monitor(bool force);
  PetscErrorCode CheckUnusedOptions();
  PetscErrorCode CheckMissingValues();
  PetscErrorCode MeasureWallSlip();
  // The Lagrangian sets of a snapshot. fluid_at_points: the fluid's velocity
  // at the flaps' points of the snapshot (all flaps, interleaved); without it
  // the step's U_ib stands in (the metadata of a restart only needs shapes).
  std::vector<LagrangianSet> Bodies(const std::vector<double> *fluid_at_points = nullptr) const;
  PetscErrorCode PrintSetup();
  // Refuses a grid whose memory estimate exceeds the machine's (before allocating it).
  PetscErrorCode CheckMemory();
  PetscErrorCode RunLoop();  // Run() without the record of a failure
  bool Finished() const;
  std::string EndReason() const;  // what ended a completed run (summary.json's ended_by)
  PetscReal EndTime() const;

  FieldWriter fields_;
  CsvWriter timeseries_;
  // The fluid's velocity at the flaps' points of a snapshot, u at their
  // current points (WriteFields), in a transfer of its own (not the coupling's).
  IBTransfer snapshot_transfer_;
  std::vector<Eigen::Vector2d> flap_bases0_;  // the flaps' initial bases (AdvanceStructure)
  PetscLogDouble wall_start_ = 0, wall_loop_start_ = 0, wall_last_monitor_ = 0;
  PetscInt last_monitor_step_ = 0;
  std::vector<double> step_times_;  // wall time of each timed step (after the warm-up)
  bool timed_stage_ = false;
  PetscErrorCode TimingSummary(JsonObject *o);
  // Checkpoint and restart (io/checkpoint.hpp).
  PetscErrorCode PrepareOutputDirectory();
  PetscErrorCode WriteCheckpointNow();
  PetscErrorCode RestartFromCheckpoint();
  // The run's physics and discretisation, each value named by its option
  // (the grid's, the kernel's and the case's): written into every checkpoint,
  // compared on a restart.
  std::vector<std::pair<std::string, double>> RunIdentity() const;
  // -restart latest: the newest checkpoint in the output directory that
  // verifies (io/checkpoint.hpp), the ones skipped named with the reason.
  PetscErrorCode ChooseLatestCheckpoint();
  // After a restart from a checkpoint older than the newest: the newer ones
  // (an abandoned branch of the run) moved into abandoned-<step>/.
  PetscErrorCode SetAsideNewerCheckpoints();
  DirectoryLock lock_;  // on the output directory, for the run's life
  PetscErrorCode CheckpointDue(bool *due);
  std::vector<std::pair<std::string, Vec>> CheckpointVecs();
  bool restarted_ = false, interrupted_ = false;
  std::vector<std::string> timeseries_columns_;
  PetscInt start_step_ = 0;
  double last_checkpoint_wall_ = 0;
  std::vector<std::string> checkpoints_;  // written by this run, oldest first
  size_t checkpoints_written_ = 0;
  PetscInt next_field_time_index_ = 1;
  PetscReal t_final_ = 0;  // effective end time (0: none)
};

}  // namespace rf
