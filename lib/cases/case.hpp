// A case is one set-up of the application (-case <name>): it chooses the grid's
// defaults, reads its own options, derives its parameters, hands over its
// bodies (CaseBodies), sets the initial state and adds its own columns to
// timeseries.csv and keys to summary.json. Data flow one way: the simulation
// (run/simulation.hpp) builds the grid and the flow solver, asks the case for
// its bodies and installs them; the case's hooks then see the run through a
// read-only RunState, and never the Simulation itself. The time step
// (run/simulation.cpp, coupling/) is the same for every case.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "body/wall.hpp"
#include "coupling/coupling.hpp"
#include "fluid/fluid_solver.hpp"
#include "grid/staggered_grid.hpp"
#include "io/checkpoint.hpp"
#include "io/json.hpp"
#include "structure/filament_system.hpp"

namespace rf {

// What a case's bodies are built on: the grid (null for a case without a
// flow) and the delta kernel's half-width in cells (the wall's points keep
// their kernels inside the domain).
struct BuildContext {
  MPI_Comm comm = MPI_COMM_NULL;
  const StaggeredGrid *grid = nullptr;
  double kernel_half_width = 0;
  // The case's wall on this grid (Wall::Create); an error without a grid.
  PetscErrorCode CreateWall(const WallOptions &opt, const PhysicalParameters &phys, std::unique_ptr<Wall> *wall) const {
    PetscFunctionBeginUser;
    PetscCheck(grid, comm, PETSC_ERR_ORDER, "the case's wall needs the flow's grid");
    *wall = std::make_unique<Wall>();
    PetscCall((*wall)->Create(comm, opt, phys, *grid, kernel_half_width));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
};

// What a case hands over to the simulation: its bodies, each optional.
struct CaseBodies {
  std::unique_ptr<Wall> wall;             // the eye wall (Wall::Create)
  std::unique_ptr<FilamentSystem> flaps;  // the flaps; their bases are their first nodes
  FlapDrive flap_drive;                   // how the flaps are driven (with flaps)
};

// The run as a case's hooks see it, after set-up: read-only. The null
// pointers are what the case does not have.
struct RunState {
  MPI_Comm comm = MPI_COMM_NULL;
  PetscReal t = 0, dt = 0;      // the time and the last step taken
  PetscInt step = 0;
  PetscReal dt_run = 0;         // the run's fixed step (-dt, adjusted to a whole number per period)
  std::string output_dir;
  const StaggeredGrid *grid = nullptr;
  const FluidSolver *fluid = nullptr;
  const Wall *wall = nullptr;
  const FilamentSystem *flaps = nullptr;
  const Coupling *coupling = nullptr;
  FlowNorms norms;  // of the current velocity
};

// What the initial condition sets: the flow's fields and the flaps' state.
struct InitialState {
  MPI_Comm comm = MPI_COMM_NULL;
  PetscReal dt_run = 0;  // the run's fixed step
  const StaggeredGrid *grid = nullptr;
  const Wall *wall = nullptr;
  Vec u = nullptr, v = nullptr, p = nullptr;  // null without a flow
  FilamentSystem *flaps = nullptr;
};

// One documented default of a case: name = value, set where the user gave
// neither the option nor any of unless (the options it excludes).
struct OptionDefault {
  std::string name, value;
  std::vector<std::string> unless = {};
};

class Case {
 public:
  virtual ~Case() = default;
  virtual std::string Name() const = 0;

  // The case's documented defaults (docs/OPTIONS.md, "Cases"): put into the
  // options database before any option is read, where the user gave no value
  // (ApplyCaseDefaults), so that -case NAME alone runs the case and -help
  // shows the values it runs with; the case files state what differs.
  virtual std::vector<OptionDefault> DefaultOptions() const { return {}; }
  // Reads the case's options and derives its parameters. Collective.
  virtual PetscErrorCode SetFromOptions(MPI_Comm comm) = 0;
  // Grid defaults, applied after SetFromOptions (so that they may follow the
  // case's options, e.g. the bottom's condition) and before the -grid_*
  // options are read.
  virtual void SetGridDefaults(GridSpec *) const {}
  // Whether the case has a flow field (structure-only cases do not).
  virtual bool HasFluid() const { return true; }
  // Whether the case has immersed boundaries (then -ib_kernel is read).
  virtual bool HasImmersedBoundary() const { return false; }
  virtual PetscReal Reynolds() const = 0;
  // Run length when the user gave neither -t_final, -periods nor -max_steps (0: none).
  virtual PetscReal DefaultFinalTime() const { return 0; }
  // Period of the wall motion (0: the case has none). A case with a period runs
  // with a fixed step adjusted to a whole number of steps per period.
  virtual PetscReal Period() const { return 0; }
  // Whether the case asks the run to stop now (e.g. its periodic state was reached).
  virtual bool RequestsStop() const { return false; }

  // Builds the case's bodies and derives the parameters that depend on the
  // grid. Called once the grid and the fluid solver exist, before any output
  // is written; the simulation then installs the bodies and builds the
  // coupling for them. Collective.
  virtual PetscErrorCode Build(const BuildContext &, CaseBodies *) { return PETSC_SUCCESS; }

  // Opens the case's own output files, once the output directory exists.
  virtual PetscErrorCode OpenOutput(const RunState &) { return PETSC_SUCCESS; }

  // Derived parameters: printed at start-up and written to summary.json.
  virtual JsonObject Parameters() const = 0;

  // Sets the initial state of the simulation's fields and bodies.
  virtual PetscErrorCode SetInitialCondition(const InitialState &init) = 0;

  // Extra columns of timeseries.csv, and their values at the current step.
  virtual std::vector<std::string> Columns() const { return {}; }
  virtual PetscErrorCode ColumnValues(const RunState &, std::vector<double> *) { return PETSC_SUCCESS; }

  // Called after every completed step (after the diagnostics), e.g. to record
  // samples for the case's own analysis.
  virtual PetscErrorCode AfterStep(const RunState &) { return PETSC_SUCCESS; }

  // The values that make the case's run what it is (its physics and its
  // bodies' discretisation), each named by the option that sets it: a restart
  // refuses a checkpoint written with other values (Simulation::RunIdentity).
  virtual void Identity(std::vector<std::pair<std::string, double>> *) const {}

  // Checkpoint of the case's own state (its diagnostics' accumulators).
  virtual void SaveState(StateBag *) const {}
  virtual PetscErrorCode LoadState(MPI_Comm, const StateBag &) { return PETSC_SUCCESS; }
  // Called on a restart after LoadState, before any output file is reopened:
  // refuses options that cannot continue the checkpoint's run (nothing is
  // written then) and adapts the case's state to the options.
  virtual PetscErrorCode Resume(const RunState &) { return PETSC_SUCCESS; }
  // Re-opens the case's own output files after a restart, truncated to their
  // length at the checkpoint (the bag holds it).
  virtual PetscErrorCode ReopenOutput(const RunState &, const StateBag &) { return PETSC_SUCCESS; }

  // Case-specific keys of summary.json (top level), at the end of the run.
  virtual PetscErrorCode AddSummary(const RunState &, JsonObject *) { return PETSC_SUCCESS; }
};

struct CaseInfo {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Case>()> create;
};

// Every case the application knows.
const std::vector<CaseInfo> &CaseRegistry();
// The case called name; an input error listing the valid names otherwise.
PetscErrorCode CreateCase(MPI_Comm comm, const std::string &name, std::unique_ptr<Case> *c);
// The case named by -case (default_name if none), with its DefaultOptions()
// and, for a case with a flow, the flow solver's (the tuned pressure solver of
// docs/PERFORMANCE.md and the progress interval) set in the options database
// where it holds no value (ApplyCaseDefaults). Call before any option is read.
PetscErrorCode CreateCaseFromOptions(MPI_Comm comm, const std::string &default_name, std::unique_ptr<Case> *c);

}  // namespace rf
