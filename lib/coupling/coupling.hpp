// The coupling of the flow and the immersed bodies: the one place that knows
// the order of a time step's body work (STYLE.md, IBAMR's IBStrategy).
//
// Simulation::Advance() is, for every scheme,
//     coupling->BeforePredictor(t, h);   // e.g. the flaps' step from u^n (paper's scheme)
//     fluid->Predict(h);                 // u* (fluid/fluid_solver.hpp)
//     (the wall frame's body force on u*)
//     coupling->AfterPredictor(t, h);    // Lagrangian forces, bodies' step, projection
// and on return of AfterPredictor (u, v, p) hold the flow at t^{n+1} (divergence
// free to the Poisson tolerance) and the flaps are committed at t^{n+1}. The
// cases without a flow (cantilever, hanging_chain) have no coupling: their
// flaps take StepFlaps() under their drive alone (Simulation::AdvanceStructure).
//
// Implementations (chosen once, by -wall_treatment):
//   ConstraintCoupling (coupling/constraint.hpp)   the wall as the domain's boundary,
//       one constraint solve for the buckle's and the flaps' forces (MODEL.md section 10);
//   PaperCoupling (coupling/paper_scheme.hpp)      the immersed wall in the lab frame with
//       direct forcing and the flaps' Goldstein feedback (MODEL.md sections 3, 6).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "body/wall.hpp"
#include "fluid/fluid_solver.hpp"
#include "ib/delta_kernel.hpp"
#include "ib/feedback.hpp"
#include "ib/transfer.hpp"
#include "io/checkpoint.hpp"
#include "io/json.hpp"
#include "structure/filament_system.hpp"

namespace rf {

// How the flaps are driven: by the fluid, by gravity and a damping
// (verification cases), and by their bases, fixed or moving with the wall.
struct FlapDrive {
  bool fluid = true;                 // coupled to the flow (-flap_coupling)
  FeedbackGains gains;               // -coupling_beta1, -coupling_beta2 (paper's scheme)
  double eps = 0.018;                // rho_1 / (rho_f L): filament force -> fluid force density
  Eigen::Vector2d gravity{0, 0};     // -gravity
  double damping = 0;                // -flap_damping: acceleration -damping X_t
  bool bases_move_with_wall = false; // the bases translate with the wall (lab frame)
  double length_error_max = 1e-3;    // -flap_length_error_max: a larger |X_s.X_s - 1| stops the run
  PetscInt coupling_iterations = 6;  // -coupling_iterations: of the implicit fluid-side feedback forcing
  double coupling_rtol = 1e-3;       // -coupling_rtol
};

// The flaps' step to t + h (FilamentSystem::Step), committed: the drive's
// gravity and damping, their bases at bases0 + (shift, 0) (the initial ones,
// shift the wall's displacement at t + h when they move with it), and a
// scheme's own load, the explicit accelerations a and a relaxation of the
// velocity at the rate `rate` towards `target` (both 2 per point, all flaps
// in order; empty: none).
PetscErrorCode StepFlaps(MPI_Comm comm, const FlapDrive &drive, const std::vector<Eigen::Vector2d> &bases0,
                         double shift, double h, const std::vector<double> &a, double rate,
                         const std::vector<double> &target, FilamentSystem *flaps);
// The flaps as flat arrays of Lagrangian points (ib/transfer.hpp): one group
// per flap, in order, and their current points (2 per point).
std::vector<PointGroup> FlapGroups(const FilamentSystem &flaps);
void FlapPositions(const FilamentSystem &flaps, std::vector<double> *xy);

// The slip of a set of points, |J u - V| per point (velocity scale U = 1).
struct SlipReport {
  double max = 0;       // largest over the points
  double rms = 0;       // RMS over the points, Lagrangian weights
  double tip = 0;       // largest at the flaps' free ends
  int body = 0;         // where the largest lies: the flap's number ...
  double s = 0;         // ... and the point's arclength
};

// What a coupling acts on; owned by the Simulation, which outlives the coupling.
struct CouplingTargets {
  MPI_Comm comm = MPI_COMM_NULL;
  const StaggeredGrid *grid = nullptr;
  FluidSolver *fluid = nullptr;
  DeltaKernel kernel;
  Wall *wall = nullptr;              // null without a wall
  FilamentSystem *flaps = nullptr;   // null without flaps
  const FlapDrive *drive = nullptr;  // with flaps
};

class Coupling {
 public:
  virtual ~Coupling() = default;
  virtual const char *Name() const = 0;
  // Once, when every body exists and before the initial condition.
  virtual PetscErrorCode Setup(const CouplingTargets &targets) = 0;
  virtual PetscErrorCode BeforePredictor(double t, double h) = 0;
  virtual PetscErrorCode AfterPredictor(double t, double h) = 0;

  // The first step from rest in sub-steps: h/2^L twice, then h/2^(L-1), ...,
  // h/2 (Simulation::Advance); 0: one step.
  virtual PetscInt StartupLevels() const { return 0; }

  // The flaps' slip (of the step just taken) and the wall's. WallSlip is
  // measured when asked (collective: it interpolates the flow at the wall's
  // points), only for the rows of timeseries.csv, whose statistics it feeds.
  virtual SlipReport FlapSlip() const = 0;
  virtual PetscErrorCode WallSlip(double *slip) = 0;
  // The force per unit length each body exerts on the fluid (fluid scaling),
  // at its points, for output: the wall's (2 per point) and the flaps' (F).
  virtual const std::vector<double> &WallForce() const = 0;

  // Extra columns of timeseries.csv (after the wall's, before the case's) and
  // their values for the last step.
  virtual std::vector<std::string> Columns() const { return {}; }
  virtual void ColumnValues(std::vector<double> *) const {}
  // The scheme's keys of summary.json, in its wall and flaps blocks (null
  // when the case has no such body), after the bodies' own keys.
  virtual void AddSummary(JsonObject * /*wall*/, JsonObject * /*flaps*/) const {}
  virtual void SaveState(StateBag *) const {}
  virtual PetscErrorCode LoadState(MPI_Comm, const StateBag &) { return PETSC_SUCCESS; }
  // The state a retried step starts from (Simulation::Advance keeps it in
  // memory at the start of every step): by default the checkpoint's.
  virtual void SaveStepState(StateBag *bag) const { SaveState(bag); }
  virtual PetscErrorCode LoadStepState(MPI_Comm comm, const StateBag &bag) { return LoadState(comm, bag); }

  // A step whose solve fails. With failures allowed (Simulation::Advance, when
  // -run_step_retries > 0 and the step may still be halved), AfterPredictor
  // returns success with Failure() naming the cause, and the caller restores
  // the step's start and takes it in two halves; otherwise the failure is the
  // error (status 2) with the same message.
  virtual bool Recoverable() const { return false; }  // whether it ever reports a failure
  void AllowFailure(bool allow) {
    allow_failure_ = allow;
    failure_.clear();
  }
  const std::string &Failure() const { return failure_; }

 protected:
  PetscErrorCode Fail(MPI_Comm comm, const std::string &why) {
    if (!allow_failure_) SETERRQ(comm, kErrRuntime, "%s", why.c_str());
    failure_ = why;
    return PETSC_SUCCESS;
  }

 private:
  bool allow_failure_ = false;
  std::string failure_;
};

// The coupling of -wall_treatment (WallTreatment): immersed, the paper's
// scheme (coupling/paper_scheme.hpp); boundary, an input error until the
// constraint coupling lands. Without a wall (wall null: taylor_green, a flow
// without bodies) the paper's scheme, which then only projects.
PetscErrorCode CreateCoupling(MPI_Comm comm, const WallOptions *wall, std::unique_ptr<Coupling> *coupling);

}  // namespace rf
