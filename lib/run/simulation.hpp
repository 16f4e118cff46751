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
#include "ib/joint_forcing.hpp"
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
  bool penalty_direct = false;       // -coupling_penalty_direct: that forcing solved exactly (sparse LDL^T)
  PetscInt subiterations = 0;        // -coupling_subiterations: most repeats per step of flap step <-> forcing
  double subiteration_tol = 1e-3;    // -coupling_subiteration_tol: on the change of J u** (velocity scale U)
  double multiplier = 0;             // -coupling_multiplier: Uzawa factor of the passes (0: off)
  bool joint = false;                // -coupling_joint_forcing: the wall's and the flaps' points forced together
  double joint_regularization = 1;   // -coupling_joint_regularization: of its matrix, relative to the diagonal
  PetscInt smoothing = 0;            // -coupling_smoothing: passes of [1 2 1]/4 along the flaps (ib/transfer.hpp)
  PetscInt projection_passes = 0;    // -coupling_projection_passes: joint forcings of the projected velocity (0: none)
  double projection_tol = 3e-3;      // -coupling_projection_tol: the flaps' slip after the projection that calls them
  double projection_reduction = 0.8; // -coupling_projection_reduction: a pass lowering the slip less ends them
  bool projection_krylov = false;    // -coupling_projection_krylov: the corrections as GMRES on J P S
  double projection_krylov_weighting = 0;   // -coupling_projection_krylov_weighting: power of |r0| in its weights
  double projection_krylov_flap_weight = 1; // -coupling_projection_krylov_flap_weight: of the flaps' rows
  double projection_krylov_max_growth = 0;  // -coupling_projection_krylov_max_growth: bound on |m| / |M^-1 r0| (0: none)
  double projection_krylov_max_energy = 0;  // -coupling_projection_krylov_max_energy: bound on the energy added / KE (0: none)
  double projection_krylov_bound_slip = 0;  // -coupling_projection_krylov_bound_slip: the bounds hold below this residual (0: always)
  bool projection_new_positions = false;    // -coupling_projection_new_positions: correct at X^{n+1}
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
  bool Finished() const;
  PetscReal EndTime() const;

  FieldWriter fields_;
  CsvWriter timeseries_;
  PetscErrorCode AdvanceFlaps(PetscReal h, bool commit);
  PetscErrorCode StepFlaps(PetscReal h, const std::vector<double> &U, bool commit);
  PetscErrorCode SpreadFlapForces(PetscReal h, const std::vector<double> &V);
  PetscErrorCode CoupleFlaps(PetscReal h);
  PetscErrorCode CorrectAfterProjection(PetscReal h);
  PetscErrorCode CorrectAfterProjectionKrylov(PetscReal h, std::vector<double> *correction, PetscInt *passes);
  Vec ucorr_ = nullptr, vcorr_ = nullptr;  // a correction's velocity (CorrectAfterProjection)
  Vec pcorr_ = nullptr;                    // the pressure before the corrections (Krylov)
  // The Krylov corrections' velocity fields: u^{n+1} before them and
  // sqrt(dA) u^{n+1}, the square roots of the faces' control areas, and
  // sqrt(dA) P S z_j per direction.
  Vec u0corr_ = nullptr, v0corr_ = nullptr, u0area_ = nullptr, v0area_ = nullptr;
  Vec uarea_ = nullptr, varea_ = nullptr;
  std::vector<Vec> du_dir_, dv_dir_;
  PetscErrorCode EnsureCorrectionFields(PetscInt k);
  double krylov_residual_error_max_ = 0;   // largest |r_true - r_GMRES| after the Krylov corrections
  double krylov_growth_max_ = 0;         // largest |m| / |M^-1 r0| of the increments applied (Krylov)
  long long krylov_growth_stops_ = 0;    // GMRES iterations ended by -coupling_projection_krylov_max_growth
  double krylov_energy_max_ = 0;         // largest kinetic energy added by the increments applied / the flow's
  long long krylov_energy_stops_ = 0;    // GMRES iterations ended by -coupling_projection_krylov_max_energy
  double krylov_energy_error_max_ = 0;   // largest |energy added - GMRES's prediction| / the flow's energy
  double krylov_orthogonality_error_max_ = 0;  // largest ||r|_D - |c|_2| / |r0|_D in the GMRES iterations
  PetscInt projection_passes_last_ = 0, projection_passes_total_ = 0, projection_steps_ = 0;
  double projection_share_max_ = 0;  // largest share of the correction in the flaps' force on the fluid
  PetscErrorCode ForceWall(PetscReal h, std::vector<double> *F);
  Vec ustar_saved_ = nullptr, vstar_saved_ = nullptr;  // u* before the flaps' forcing (sub-iterations)
  PetscInt subiterations_last_ = 0;  // repeated passes of the last step's sub-iterated coupling
  double subiteration_change_last_ = 0;
  IBTransfer wall_transfer_, flap_transfer_;
  // The flaps' points after the step, X^{n+1}, in a transfer of its own so
  // that the step's weights (flap_transfer_, at X^n) are left as they are:
  // for the corrections of the projected velocity there
  // (-coupling_projection_new_positions) and for the fluid's velocity u^{n+1}
  // at the flaps' points of a snapshot (WriteFields).
  IBTransfer flap_transfer_new_;
  std::vector<PointGroup> flap_groups_;  // one per flap, in the order of flaps->flaps
  void GatherFlapPositions();            // flap_xy_ = the flaps' current points
  std::vector<double> flap_xy_, flap_U_, flap_U_points_, flap_V_, flap_I_, flap_dsall_, flap_G_, flap_W_;
  PenaltyForcing flap_forcing_;
  std::vector<Eigen::Vector2d> flap_bases0_;
  std::vector<std::vector<double>> flap_ds_;
  Vec flap_fx_ = nullptr, flap_fy_ = nullptr;
  DirectForcing wall_forcing_;
  JointForcing joint_forcing_;
  std::vector<double> flap_joint_F_;  // the joint forcing's last increment at the flaps' points (fluid force)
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
