// The simulation's set-up: the options read and checked, the objects built
// in order, the start-up report, -help (run/simulation.hpp).
#include "run/simulation.hpp"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <ctime>
#include <sstream>

#include "core/log_events.hpp"
#include "core/options_files.hpp"
#include "coupling/constraint.hpp"

namespace rf {
namespace {

// Options that PETSc itself reads only at PetscFinalize (or that only steer the
// unused-option report): never reported as unused.
bool ReadAtFinalize(const char *name) {
  const char *known[] = {"run_traceback", "log_view", "log_summary", "options_left", "malloc_dump", "malloc_debug", "memory_view",
                         "objects_dump", "log_view_memory", "log_trace", "info", "help", "options_view", "log_all"};
  for (const char *k : known) {
    size_t n = std::char_traits<char>::length(k);
    if (!std::strncmp(name, k, n)) return true;
  }
  return false;
}

// More steps per period than any study needs: a smaller -dt is a typing error
// (and would overflow the step counter over a few periods).
constexpr double kMaxStepsPerPeriod = 1e8;

// Bytes per grid cell of a run with a flow: about 4 times the measured growth
// of the peak memory of the retina case with the grid (520 bytes per cell on 2
// ranks with the FFT solver, from refine 1 to 2: the flow's vectors, the
// pressure matrix, the snapshot writer's fields); BoomerAMG's hierarchy needs more.
constexpr double kBytesPerCell = 2048;

}  // namespace

PetscErrorCode Simulation::Setup() {
  PetscFunctionBeginUser;
  wall_start_ = MPI_Wtime();
  QuietHdf5();  // HDF5's failures are reported as one line by their callers
  PetscCall(CheckMissingValues());
  PetscCall(CheckIntegerOptions(comm));
  {
    // The case first: its documented defaults go into the options database
    // before any option is read.
    PetscCall(CreateCaseFromOptions(comm, "retina", &problem));
  }
  PetscCall(run.Read(comm, "retina"));
  PetscCall(run.Validate(comm));
  if (run.timing) PetscCall(PetscLogDefaultBegin());
  (void)Events();
  PetscCall(problem->SetFromOptions(comm));
  problem->SetGridDefaults(&grid_spec);  // after the case's options: they may choose the bottom's condition

  if (problem->HasImmersedBoundary()) PetscCall(DeltaKernel::FromOptions(comm, &kernel));
  if (problem->HasFluid()) {
    PetscCall(grid_spec.SetFromOptions(comm));
    PetscCall(CheckMemory());
    grid = std::make_unique<StaggeredGrid>();
    PetscCall(grid->Create(comm, grid_spec));
    fluid = std::make_unique<FluidSolver>();
    PetscCall(fluid->Create(*grid, problem->Reynolds()));
    const PetscReal limit = fluid->DiffusionDtLimit();
    PetscCheck(run.dt <= limit, comm, kErrInput,
               "-dt %g exceeds the explicit-diffusion stability limit %g = Re / (4 (1/dx^2 + 1/dy^2)) "
               "of this grid (Re %g, dx %g, dy_min %g)",
               (double)run.dt, (double)limit, (double)problem->Reynolds(), (double)grid->dx, (double)grid->MinDy());
    if (run.dt_max == 0) run.dt_max = 0.9 * limit;
    PetscCheck(run.dt_max <= limit, comm, kErrInput,
               "-run_dt_max %g exceeds the explicit-diffusion stability limit %g of this grid", (double)run.dt_max,
               (double)limit);
  }
  if (fluid) PetscCall(probes.SetFromOptions(comm, *grid));
  {
    CaseBodies bodies;
    PetscCall(problem->Build({comm, grid.get(), kernel.HalfWidth()}, &bodies));
    PetscCall(InstallBodies(std::move(bodies)));
  }
  if (fluid) {  // the coupling of the flow and the case's bodies, chosen once
    PetscCall(CreateCoupling(comm, wall ? &wall->options : nullptr, &coupling));
    PetscCall(coupling->Setup({comm, grid.get(), fluid.get(), kernel, wall.get(), flaps.get(), &flap_drive}));
    if (flaps && flap_drive.fluid) PetscCall(snapshot_transfer_.Create(*grid, kernel));
  }
  if (!fluid)
    PetscCheck(run.dt > 0, comm, kErrInput, "case '%s' has no flow: give a fixed -dt", run.case_name.c_str());
  const PetscReal period = problem->Period();
  if (period > 0) {
    // A whole number of steps per period, so that period averages are exact.
    PetscCheck(run.dt > 0, comm, kErrInput,
               "case '%s' follows the wall's period: give a fixed -dt (it is adjusted to a whole number of steps "
               "per period), not -run_cfl_target",
               run.case_name.c_str());
    const double per_real = std::ceil(period / run.dt - 1e-9);
    PetscCheck(per_real <= kMaxStepsPerPeriod, comm, kErrInput,
               "-dt %g gives %.4g time steps per period (T = %g); at most %.0e are allowed: give a larger -dt",
               (double)run.dt, per_real, (double)period, kMaxStepsPerPeriod);
    const PetscInt per = (PetscInt)per_real;
    const PetscReal adjusted = period / per;
    if (std::fabs(adjusted - run.dt) > 1e-12 * run.dt)
      PetscCall(PetscPrintf(comm, "time step: -dt %g adjusted to %.10g = T / %" PetscInt_FMT " (T = %.10g)\n",
                            (double)run.dt, (double)adjusted, per, (double)period));
    run.dt = adjusted;
  }
  PetscCheck(!(run.periods > 0 && run.t_final > 0), comm, kErrInput, "give -t_final or -periods, not both");
  if (run.periods > 0) {
    PetscCheck(period > 0, comm, kErrInput, "-periods needs a case with a wall motion (case '%s' has none)",
               run.case_name.c_str());
    t_final_ = run.periods * period;
  } else {
    t_final_ = run.t_final;
  }
  if (t_final_ == 0 && run.max_steps < 0) t_final_ = problem->DefaultFinalTime();
  PetscCheck(t_final_ > 0 || run.max_steps >= 0, comm, kErrInput,
             "no run length: give -t_final, -periods or -max_steps");
  if (run.dt > 0 && t_final_ > 0 && !(run.max_steps >= 0 && run.max_steps < t_final_ / run.dt)) {
    // The step counter is a PetscInt: a run longer than it can count would wrap.
    const double steps = std::ceil(t_final_ / run.dt);
    PetscCheck(steps < (double)PETSC_MAX_INT, comm, kErrInput,
               "the run length t_final = %g at -dt %g takes %.4g steps; the step counter holds at most %d: give a "
               "larger -dt or a shorter run",
               (double)t_final_, (double)run.dt, steps, (int)PETSC_MAX_INT);
  }

  PetscCall(CheckUnusedOptions());

  // Every check has passed: from here on files are written.
  PetscCall(PrepareOutputDirectory());
  std::string options_record;  // options_used.txt's text (a restart's: appended once the checkpoint is accepted)
  {
    // The record of the options, composed on rank 0 in memory and written
    // with the outcome shared (a failed write is an error on every rank).
    PetscMPIInt rank, size;
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    PetscCallMPI(MPI_Comm_size(comm, &size));
    char *buf = nullptr;
    size_t len = 0;
    FILE *mem = rank == 0 ? open_memstream(&buf, &len) : nullptr;
    PetscCheck(rank != 0 || mem, PETSC_COMM_SELF, PETSC_ERR_MEM, "open_memstream failed");
    PetscViewer v;
    PetscCall(PetscViewerASCIIOpenWithFILE(comm, rank == 0 ? mem : PETSC_STDOUT, &v));
    if (restarted_) PetscCall(PetscViewerASCIIPrintf(v, "\n# ---- restarted from %s\n", run.restart.c_str()));
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    PetscCall(PetscViewerASCIIPrintf(v, "# retinaflaps, git revision %s, %s, %d MPI ranks\n", GitRevision(), date,
                                     (int)size));
    PetscCall(PetscViewerASCIIPrintf(v, "# Every option in the database; usable as -options_file.\n"));
    PetscCall(PetscOptionsView(nullptr, v));
    PetscCall(PetscViewerDestroy(&v));
    if (mem) {
      std::fclose(mem);
      options_record.assign(buf, len);
      std::free(buf);
    }
    if (!restarted_) PetscCall(WriteTextFileAtomic(comm, run.output_dir + "/options_used.txt", options_record));
  }
  PetscCall(fields_.Create(comm, grid.get(), run.output_dir));
  std::vector<std::string> cols = {"t", "step", "dt"};
  if (fluid) for (const char *c : {"cfl", "kinetic_energy", "max_div", "pressure_its"}) cols.push_back(c);
  if (flaps) {
    for (const Filament &f : flaps->flaps) {
      cols.push_back("tip_x_" + f.name);
      cols.push_back("tip_y_" + f.name);
    }
    cols.push_back("flap_length_error");
    if (flap_drive.fluid && fluid) {
      cols.push_back("flap_slip");
      cols.push_back("flap_slip_tip");
      cols.push_back("flap_slip_rms");
      cols.push_back("flap_slip_flap");
      cols.push_back("flap_slip_s");
    }
    if (flaps->spring.enabled) {
      cols.push_back("tip_distance_ratio");
      cols.push_back("tip_spring_force");
    }
  }
  if (wall) {
    cols.push_back("wall_displacement");
    cols.push_back("wall_velocity");
    cols.push_back("wall_slip");
  }
  if (coupling)
    for (const std::string &c : coupling->Columns()) cols.push_back(c);
  for (const std::string &c : problem->Columns()) cols.push_back(c);
  if (restarted_) {
    timeseries_columns_ = cols;
    PetscCall(RestartFromCheckpoint());
    PetscCall(AppendTextFile(comm, run.output_dir + "/options_used.txt", options_record));
  } else {
    PetscCall(timeseries_.Open(comm, run.output_dir + "/timeseries.csv", cols));
    if (!probes.Empty()) PetscCall(probes.Open(run.output_dir + "/probes.csv"));
    PetscCall(problem->OpenOutput(State()));
  }
  PetscCall(PrintSetup());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::CheckMissingValues() {
  PetscFunctionBeginUser;
  // An option of the application given without a value: PETSc would ignore it
  // silently (keeping the default) unless it is a flag.
  {
    const char *ours[] = {"case", "output_dir", "dt", "t_final", "max_steps", "periods", "run_", "io_", "grid_",
                          "reynolds", "alpha_deg", "saccade_", "eye_radius", "fluid_", "flap_", "buckle_", "wall_",
                          "ib_", "probes", "coupling_", "tip_", "cantilever_", "chain_", "gravity", "restart",
                          "pressure_fft", "pressure_guess_history"};
    const char *flags[] = {"run_strict_options", "run_traceback", "run_timing", "io_initial_fields", "io_final_fields",
                           "io_checkpoint_final", "output_overwrite", "flap_coupling", "run_until_periodic",
                           "pressure_fft"};
    char *all = nullptr;
    PetscCall(PetscOptionsGetAll(nullptr, &all));
    std::istringstream in(all ? all : "");
    std::vector<std::string> tok;
    for (std::string w; in >> w;) tok.push_back(w);
    PetscCall(PetscFree(all));
    auto is_name = [](const std::string &w) {
      return w.size() > 1 && w[0] == '-' && !(std::isdigit((unsigned char)w[1]) || w[1] == '.');
    };
    for (size_t k = 0; k < tok.size(); ++k) {
      if (!is_name(tok[k]) || (k + 1 < tok.size() && !is_name(tok[k + 1]))) continue;
      const std::string n = tok[k].substr(1);
      bool mine = false, flag = false;
      for (const char *o : ours) mine = mine || n.rfind(o, 0) == 0;
      for (const char *f : flags) flag = flag || n == f;
      PetscCheck(!mine || flag, comm, kErrInput, "option -%s needs a value", n.c_str());
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::CheckUnusedOptions() {
  PetscFunctionBeginUser;
  PetscInt n;
  char **names, **values;
  PetscCall(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::vector<std::string> unused;
  for (PetscInt k = 0; k < n; ++k)
    if (!ReadAtFinalize(names[k])) unused.push_back(std::string("-") + names[k] + (values[k] ? std::string(" ") + values[k] : ""));
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  if (unused.empty()) PetscFunctionReturn(PETSC_SUCCESS);
  const std::string list = Join(unused, ", ");
  PetscCheck(!run.strict_options, comm, kErrInput,
             "options given but not used by case '%s' (misspelt, or for another case): %s", run.case_name.c_str(),
             list.c_str());
  PetscCall(PetscPrintf(comm, "WARNING: options given but not used by case '%s' (misspelt, or for another case): %s\n",
                        run.case_name.c_str(), list.c_str()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::PrintSetup() {
  PetscFunctionBeginUser;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscPrintf(comm, "retinaflaps %s: case '%s' on %d MPI rank(s), output in %s\n", GitRevision(),
                        run.case_name.c_str(), (int)size, run.output_dir.c_str()));
  if (grid) {
    const StaggeredGrid &g = *grid;
    PetscCall(PetscPrintf(comm,
                          "grid: %" PetscInt_FMT " x %" PetscInt_FMT " cells on [0, %g] x [0, %g]; dx = %.6g; dy = %.6g "
                          "on [0, %g] (%" PetscInt_FMT " cells), then %" PetscInt_FMT
                          " cells stretched by %.6f (nominal %.6f), largest dy = %.6g; refinement %g\n",
                          g.nx, g.ny, (double)g.lx, (double)g.ly, (double)g.dx, (double)g.dy, (double)g.y_uniform,
                          g.ny_uniform, g.ny_stretched, (double)g.stretch_used,
                          (double)std::pow(grid_spec.stretch_ratio, 1.0 / grid_spec.refine), (double)g.MaxDy(),
                          (double)g.refine));
    PetscCall(PetscPrintf(comm, "fluid: Re = %g, explicit-diffusion limit dt <= %.4g\n", (double)fluid->reynolds,
                          (double)fluid->DiffusionDtLimit()));
  }
  PetscCall(PetscPrintf(comm, "parameters: %s\n", problem->Parameters().Dump().c_str()));
  if (run.dt > 0) PetscCall(PetscPrintf(comm, "time step: fixed dt = %g\n", (double)run.dt));
  else
    PetscCall(PetscPrintf(comm, "time step: adaptive, CFL target %g, dt <= %g\n", (double)run.cfl_target,
                          (double)run.dt_max));
  PetscCall(PetscPrintf(comm, "run length: t_final = %g, max_steps = %" PetscInt_FMT "\n", (double)t_final_,
                        run.max_steps));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::CheckMemory() {
  PetscFunctionBeginUser;
  // The fewest cells the options can give (the stretched band adds more).
  const double nx = std::round(grid_spec.nx * grid_spec.refine), ny = std::round(grid_spec.ny_uniform * grid_spec.refine);
  const double bytes = nx * ny * kBytesPerCell;
  const double pages = (double)sysconf(_SC_PHYS_PAGES), page = (double)sysconf(_SC_PAGESIZE);
  const double machine = pages > 0 && page > 0 ? pages * page : 0;
  PetscCheck(machine == 0 || bytes <= machine, comm, kErrInput,
             "the grid (at least %.0f x %.0f cells from -grid_nx %" PetscInt_FMT ", -grid_ny_uniform %" PetscInt_FMT
             " and -grid_refine %g) needs an estimated %.3g GB of memory (%.0f bytes per cell); this machine has %.3g "
             "GB",
             nx, ny, grid_spec.nx, grid_spec.ny_uniform, (double)grid_spec.refine, bytes / 1e9, kBytesPerCell,
             machine / 1e9);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::PrintAllOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  // The values shown ("now") are those the chosen case runs with: its
  // defaults are applied first, as in Setup().
  std::unique_ptr<Case> chosen;
  PetscCall(CreateCaseFromOptions(comm, "retina", &chosen));
  PetscCall(PetscPrintf(comm,
                        "The values shown are those of -case %s (its defaults and the options given; "
                        "-case NAME -help shows another case's)\n",
                        chosen->Name().c_str()));
  RunOptions r;
  PetscCall(r.Read(comm, "retina"));
  GridSpec spec;
  for (const CaseInfo &info : CaseRegistry()) {
    PetscCall(PetscPrintf(comm, "\n==== case '%s': %s\n", info.name.c_str(), info.description.c_str()));
    std::unique_ptr<Case> c = info.create();
    PetscCall(c->SetFromOptions(comm));
  }
  chosen->SetGridDefaults(&spec);
  PetscCall(PetscPrintf(comm, "\n==== immersed boundary, wall, probes, grid and pressure solver\n"));
  {
    DeltaKernel k;
    PetscCall(DeltaKernel::FromOptions(comm, &k));
    WallOptions wo;
    PetscCall(wo.SetFromOptions(comm, true));
    ConstraintOptions co;  // the constraint coupling (its KSP: -constraint_ksp_*)
    PetscCall(co.SetFromOptions(comm));
  }
  PetscCall(spec.SetFromOptions(comm));
  GridSpec small;
  small.nx = 8;
  small.ny_uniform = 8;
  small.ly = small.y_uniform;
  StaggeredGrid g;
  PetscCall(g.Create(comm, small));
  Probes pr;
  PetscCall(pr.SetFromOptions(comm, g));
  PressureSolver ps;
  PetscCall(ps.Create(g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
