// The simulation: builds every object from the options database, owns them,
// and runs the time loop (one Advance() per step, then diagnostics, guards and
// output). The order of the sub-steps of a time step lives in Advance() only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "body/wall.hpp"
#include "cases/case.hpp"
#include "fluid/fluid_solver.hpp"
#include "ib/direct_forcing.hpp"
#include "ib/feedback.hpp"
#include "ib/penalty_forcing.hpp"
#include "ib/transfer.hpp"
#include "io/field_writer.hpp"
#include "io/files.hpp"
#include "io/probes.hpp"
#include "run/run_options.hpp"
#include "structure/filament_system.hpp"

namespace rf {

// How the flaps are driven: by the fluid (feedback forcing), by gravity and a
// damping (verification cases), and by their bases, fixed or moving with the wall.
struct FlapDrive {
  bool fluid = true;                 // feedback coupling to the flow (-flap_coupling)
  FeedbackGains gains;               // -coupling_beta1, -coupling_beta2
  double eps = 0.018;                // rho_1 / (rho_f L): filament force -> fluid force density
  Eigen::Vector2d gravity{0, 0};     // -gravity
  double damping = 0;                // -flap_damping: acceleration -damping X_t
  bool bases_move_with_wall = false; // the bases translate with the wall
  double length_error_max = 1e-3;    // -flap_length_error_max: a larger |X_s.X_s - 1| stops the run
  PetscInt coupling_iterations = 6;  // -coupling_iterations: of the implicit fluid-side forcing
  double coupling_rtol = 1e-3;       // -coupling_rtol
};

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

  // Builds the moving wall (for a case's Build()): its points, their transfer
  // weights and the direct forcing that imposes its velocity on the flow.
  PetscErrorCode CreateWall(const WallOptions &opt, const PhysicalParameters &phys);
  // Installs the flaps (for a case's Build()); their bases are the first nodes
  // of their initial positions.
  PetscErrorCode CreateFlaps(std::unique_ptr<FilamentSystem> system, const FlapDrive &drive);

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
  double flap_slip = 0, flap_slip_max = 0;  // max |U_ib - X_t| at the start of the last step / over the run
  double flap_slip_tip = 0, flap_slip_rms = 0;  // the last step's slip at the free ends, and its RMS over the flaps
  int flap_slip_flap = 0;                        // where the last step's largest slip lies: the flap's number
  double flap_slip_s = 0;                        // and the point's arclength
  double flap_length_error_max = 0;
  PetscInt flap_iterations_max = 0;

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
  PetscErrorCode CheckMissingValues();
  PetscErrorCode MeasureWallSlip();
  // The Lagrangian sets of a snapshot. fluid_at_points: the fluid's velocity
  // at the flaps' points of the snapshot (all flaps, interleaved); without it
  // the step's U_ib stands in (the metadata of a restart only needs shapes).
  std::vector<LagrangianSet> Bodies(const std::vector<double> *fluid_at_points = nullptr) const;
  PetscErrorCode PrintSetup();
  bool Finished() const;
  PetscReal EndTime() const;

  FieldWriter fields_;
  CsvWriter timeseries_;
  PetscErrorCode AdvanceFlaps(PetscReal h);
  PetscErrorCode StepFlaps(PetscReal h, const std::vector<double> &U);
  PetscErrorCode SpreadFlapForces(PetscReal h, const std::vector<double> &V);
  PetscErrorCode CoupleFlaps(PetscReal h);
  PetscErrorCode ForceWall(PetscReal h, std::vector<double> *F);
  IBTransfer wall_transfer_, flap_transfer_;
  // The flaps' points after the step, X^{n+1}, in a transfer of its own so
  // that the step's weights (flap_transfer_, at X^n) are left as they are:
  // for the fluid's velocity u^{n+1} at the flaps' points of a snapshot
  // (WriteFields).
  IBTransfer flap_transfer_new_;
  std::vector<PointGroup> flap_groups_;  // one per flap, in the order of flaps->flaps
  void GatherFlapPositions();            // flap_xy_ = the flaps' current points
  std::vector<double> flap_xy_, flap_U_, flap_V_, flap_I_, flap_dsall_, flap_G_, flap_W_;
  PenaltyForcing flap_forcing_;
  std::vector<Eigen::Vector2d> flap_bases0_;
  std::vector<std::vector<double>> flap_ds_;
  DirectForcing wall_forcing_;
  std::vector<double> wall_xy_, wall_target_, wall_U_;
  double wall_residual_ = 0;
  PetscLogDouble wall_start_ = 0, wall_loop_start_ = 0, wall_last_monitor_ = 0;
  PetscInt last_monitor_step_ = 0;
  std::vector<double> step_times_;  // wall time of each timed step (after the warm-up)
  bool timed_stage_ = false;
  PetscErrorCode TimingSummary(JsonObject *o);
  // Checkpoint and restart (io/checkpoint.hpp).
  PetscErrorCode PrepareOutputDirectory();
  PetscErrorCode WriteCheckpointNow();
  PetscErrorCode RestartFromCheckpoint();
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
