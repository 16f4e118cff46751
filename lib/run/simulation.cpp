#include "run/simulation.hpp"

#include <petscviewer.h>

#include <dirent.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <cstring>
#include <ctime>

#include "core/log_events.hpp"
#include "core/options_files.hpp"
#include "coupling/constraint.hpp"
#include "core/signals.hpp"
#include "io/checkpoint.hpp"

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

std::vector<std::string> CheckpointFiles(const std::string &d) {
  std::vector<std::string> files;
  if (DIR *dir = opendir(d.c_str())) {
    while (dirent *e = readdir(dir)) {
      const std::string n = e->d_name;
      if (n.rfind("checkpoint_", 0) == 0 && n.size() > 3 && n.compare(n.size() - 3, 3, ".h5") == 0) files.push_back(n);
    }
    closedir(dir);
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The step in a checkpoint's name (checkpoint_NNNNNNNNN.h5), -1 if none.
long CheckpointStep(const std::string &name) {
  const std::string base = name.substr(name.find_last_of('/') + 1);
  if (base.rfind("checkpoint_", 0) != 0) return -1;
  char *end = nullptr;
  const long s = std::strtol(base.c_str() + 11, &end, 10);
  return (end && std::strcmp(end, ".h5") == 0) ? s : -1;
}

std::string BroadcastString(MPI_Comm comm, std::string s) {
  int len = (int)s.size();
  MPI_Bcast(&len, 1, MPI_INT, 0, comm);
  s.resize(len);
  if (len) MPI_Bcast(s.data(), len, MPI_CHAR, 0, comm);
  return s;
}

std::string HumanTime(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = (long)std::lround(seconds);
  return Format("%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
}

}  // namespace

Simulation::~Simulation() {
  for (StepStart &s : step_starts_)
    for (Vec &v : s.vecs) (void)VecDestroy(&v);
}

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
    std::string text;
    if (mem) {
      std::fclose(mem);
      text.assign(buf, len);
      std::free(buf);
    }
    const std::string path = run.output_dir + "/options_used.txt";
    if (restarted_) PetscCall(AppendTextFile(comm, path, text));
    else PetscCall(WriteTextFileAtomic(comm, path, text));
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
                          "pressure_fft", "pressure_extrapolate"};
    const char *flags[] = {"run_strict_options", "run_traceback", "run_timing", "io_initial_fields", "io_final_fields",
                           "io_checkpoint_final", "output_overwrite", "flap_coupling", "run_until_periodic",
                           "pressure_fft", "pressure_extrapolate"};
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

bool Simulation::Finished() const {
  if (problem->RequestsStop()) return true;
  if (run.max_steps >= 0 && step >= run.max_steps) return true;
  if (t_final_ > 0 && t >= t_final_ * (1 - 1e-12)) return true;
  return false;
}

PetscErrorCode Simulation::ChooseTimeStep(PetscReal *dtn) {
  PetscFunctionBeginUser;
  PetscReal h = run.dt;
  if (h == 0) {
    h = norms.cfl_rate > 0 ? run.cfl_target / norms.cfl_rate : run.dt_max;
    h = PetscMin(h, run.dt_max);
    if (step > 0) h = PetscMin(h, 1.2 * dt);  // smooth growth keeps AB2 accurate
  }
  // Land exactly on t_final: a last step within 1e-3 dt of a full step is
  // taken as one, stretched by at most 0.1 % (t, a sum of hundreds of
  // thousands of steps, carries their round-off: runs of 283444 and 303690
  // steps of 1.3e-4 had ended with a step of 2e-10, at which the constraint
  // solve's GMRES did not converge).
  if (t_final_ > 0 && t + h * (1 + 1e-3) >= t_final_) h = t_final_ - t;
  *dtn = h;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::InstallBodies(CaseBodies bodies) {
  PetscFunctionBeginUser;
  PetscCheck(!bodies.wall || (grid && fluid), comm, PETSC_ERR_ORDER, "the case's wall needs the flow solver");
  wall = std::move(bodies.wall);
  flaps = std::move(bodies.flaps);
  flap_drive = bodies.flap_drive;
  flap_bases0_.clear();
  if (flaps)
    for (const Filament &f : flaps->flaps) flap_bases0_.push_back(f.Node(f.X, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

RunState Simulation::State() const {
  RunState s;
  s.comm = comm;
  s.t = t;
  s.dt = dt;
  s.step = step;
  s.dt_run = run.dt;
  s.output_dir = run.output_dir;
  s.grid = grid.get();
  s.fluid = fluid.get();
  s.wall = wall.get();
  s.flaps = flaps.get();
  s.coupling = coupling.get();
  s.norms = norms;
  return s;
}

// One time step of a case with a flow, its sub-steps in the coupling's order
// (coupling/coupling.hpp; the paper's scheme: coupling/paper_scheme.hpp). On
// return (u, v, p) hold the flow at t + h and the bodies are at t + h.
PetscErrorCode Simulation::Advance(PetscReal h) {
  PetscFunctionBeginUser;
  // The first step from rest may be taken in sub-steps h/2^L, h/2^L, h/2^(L-1),
  // ..., h/2 (summing to h; L = the coupling's StartupLevels()): the wall starts
  // at full speed, and the impulse of the first instants is then resolved.
  const PetscInt levels = step == 0 ? coupling->StartupLevels() : 0;
  PetscReal tl = t;
  for (PetscInt m = levels; m >= 0; --m) {
    const PetscReal hs = (levels == 0) ? h : h / (PetscReal)(1 << (m == levels ? m : m + 1));
    PetscCall(StepFlowRetried(tl, hs, 0));
    tl += hs;
    if (m == levels && levels > 0) {  // the second sub-step of the smallest size
      PetscCall(StepFlowRetried(tl, hs, 0));
      tl += hs;
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::StepFlowRetried(PetscReal t0, PetscReal h, PetscInt depth) {
  PetscFunctionBeginUser;
  const bool recoverable = coupling && coupling->Recoverable();
  const bool retry = recoverable && depth < run.step_retries;
  if (retry) PetscCall(SaveStepStart(depth));
  if (coupling) coupling->AllowFailure(recoverable);
  PetscCall(StepFlow(t0, h));
  std::string why = recoverable ? coupling->Failure() : std::string();
  // Test hook: the first attempt of step -run_test_fail_step fails after its solve converged.
  if (why.empty() && depth == 0 && run.test_fail_step == step + 1 && recoverable)
    why = "test hook: -run_test_fail_step " + std::to_string((long long)run.test_fail_step);
  if (why.empty()) PetscFunctionReturn(PETSC_SUCCESS);
  coupling->AllowFailure(false);
  PetscCheck(retry, comm, kErrRuntime, "step %d: %s%s", (int)(step + 1), why.c_str(),
             depth > 0 ? Format(" (the step already halved %d times: -run_step_retries %d)", (int)depth,
                                (int)run.step_retries).c_str()
                       : "");
  PetscCall(RestoreStepStart(depth));
  ++step_halvings_;
  PetscCall(PetscPrintf(comm, "step %" PetscInt_FMT ": %s\n  -> taken again as two steps of %g (halving %d of at most %d)\n",
                        step + 1, why.c_str(), (double)(h / 2), (int)depth + 1, (int)run.step_retries));
  PetscCall(StepFlowRetried(t0, h / 2, depth + 1));
  PetscCall(StepFlowRetried(t0 + h / 2, h / 2, depth + 1));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::SaveStepStart(PetscInt depth) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().step_start, 0, 0, 0, 0));
  if ((PetscInt)step_starts_.size() <= depth) step_starts_.resize(depth + 1);
  StepStart &s = step_starts_[depth];
  const auto vecs = fluid->CheckpointVecs();
  if (s.vecs.empty())
    for (const auto &nv : vecs) {
      Vec c;
      PetscCall(VecDuplicate(nv.second, &c));
      s.vecs.push_back(c);
    }
  for (size_t k = 0; k < vecs.size(); ++k) PetscCall(VecCopy(vecs[k].second, s.vecs[k]));
  s.bag = StateBag();
  fluid->SaveState(&s.bag);
  if (flaps) flaps->SaveState(&s.bag);
  if (wall) wall->SaveState(&s.bag);
  coupling->SaveStepState(&s.bag);
  PetscCall(PetscLogEventEnd(Events().step_start, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::RestoreStepStart(PetscInt depth) {
  PetscFunctionBeginUser;
  StepStart &s = step_starts_[depth];
  const auto vecs = fluid->CheckpointVecs();
  for (size_t k = 0; k < vecs.size(); ++k) PetscCall(VecCopy(s.vecs[k], vecs[k].second));
  // The Poisson solves of the failed attempt stay counted.
  const PetscInt its = fluid->pressure.total_iterations, solves = fluid->pressure.solves;
  PetscCall(fluid->LoadState(comm, s.bag));
  fluid->pressure.total_iterations = its;
  fluid->pressure.solves = solves;
  if (flaps) PetscCall(flaps->LoadState(comm, s.bag));
  if (wall) PetscCall(wall->LoadState(comm, s.bag));
  PetscCall(coupling->LoadStepState(comm, s.bag));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// One step of the flow and its bodies from t to t + h, in order.
PetscErrorCode Simulation::StepFlow(PetscReal t0, PetscReal h) {
  PetscFunctionBeginUser;
  PetscCall(coupling->BeforePredictor(t0, h));  // the paper's scheme: the flaps' step from u^n
  PetscCall(fluid->Predict(h));                 // the momentum predictor u*
  // In the wall's frame the fluid feels -dU_w/dt e_x: its exact impulse over the step.
  if (wall && wall->InWallFrame()) PetscCall(fluid->AddUniformImpulse(-(wall->Velocity(t0 + h) - wall->Velocity(t0))));
  PetscCall(coupling->AfterPredictor(t0, h));   // the bodies' forces on u*, the projection
  PetscFunctionReturn(PETSC_SUCCESS);
}

// One time step of a case without a flow: the flaps under their drive alone
// (gravity, damping; fixed bases).
PetscErrorCode Simulation::AdvanceStructure(PetscReal h) {
  PetscFunctionBeginUser;
  PetscCall(StepFlaps(comm, flap_drive, flap_bases0_, 0.0, h, {}, 0.0, {}, flaps.get()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Slip of the wall after the projection: max |U_ib - U_wall| (velocity scale
// U = 1), for a row of timeseries.csv.
PetscErrorCode Simulation::MeasureWallSlip() {
  PetscFunctionBeginUser;
  if (!wall || step == 0) PetscFunctionReturn(PETSC_SUCCESS);
  double s;
  PetscCall(coupling->WallSlip(&s));
  wall->slip_last = s;
  wall->slip_max = std::fmax(wall->slip_max, s);
  if (t >= wall->Period()) wall->slip_max_after_first_period = std::fmax(wall->slip_max_after_first_period, s);
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<LagrangianSet> Simulation::Bodies(const std::vector<double> *fluid_at_points) const {
  std::vector<LagrangianSet> bodies;
  if (flaps) {
    PetscInt offset = 0;
    for (const Filament &f : flaps->flaps) {
      LagrangianSet b;
      b.name = "flap_" + f.name;
      b.xy = f.X;
      b.scalars.emplace_back("tension", f.NodeTension());
      b.vectors.emplace_back("velocity", f.V);
      b.vectors.emplace_back("force", f.F);
      if (flap_drive.fluid && fluid)
        b.vectors.emplace_back("fluid_velocity",
                               fluid_at_points ? std::vector<double>(fluid_at_points->begin() + 2 * offset,
                                                                     fluid_at_points->begin() + 2 * (offset + f.Points()))
                                               : f.U_ib);
      offset += f.Points();
      bodies.push_back(b);
    }
  }
  if (wall) {
    LagrangianSet w;
    w.name = "wall";
    wall->Positions(t, &w.xy);
    w.vectors.emplace_back("force", coupling->WallForce());
    bodies.push_back(w);
  }
  return bodies;
}

PetscErrorCode Simulation::UpdateDiagnostics() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().diagnostics, 0, 0, 0, 0));
  if (fluid) {
    PetscCall(ComputeFlowNorms(*grid, fluid->u, fluid->v, &norms));
    cfl = dt * norms.cfl_rate;  // of the computational frame's velocity (the stability limit)
    // The kinetic energy in the lab frame, u = u' + U_w e_x.
    const double du = Frame().du;
    norms.kinetic_energy += du * norms.momentum_x + 0.5 * du * du * norms.area;
  }
  PetscCall(PetscLogEventEnd(Events().diagnostics, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::CheckHealth() {
  PetscFunctionBeginUser;
  if (flaps) {
    double e = 0;
    for (const Filament &f : flaps->flaps) e = std::fmax(e, f.LengthError());
    flap_length_error_max = std::fmax(flap_length_error_max, e);
    flap_iterations_max = std::max(flap_iterations_max, flaps->last_iterations);
    PetscCheck(std::isfinite(e) && e <= flap_drive.length_error_max, comm, kErrRuntime,
               "the flaps diverged at step %" PetscInt_FMT " (t = %g): length error max |X_s.X_s - 1| = %g exceeds "
               "-flap_length_error_max %g; reduce -dt",
               step, (double)t, e, flap_drive.length_error_max);
  }
  if (fluid) {
    PetscCheck(std::isfinite(norms.kinetic_energy) && std::isfinite(norms.cfl_rate), comm, kErrRuntime,
               "the flow diverged at step %" PetscInt_FMT " (t = %g): the velocity is not finite; reduce -dt", step,
               (double)t);
    PetscCheck(cfl <= run.cfl_max, comm, kErrRuntime,
               "the flow is diverging at step %" PetscInt_FMT " (t = %g): CFL number %g exceeds -run_cfl_max %g; "
               "reduce -dt or -run_cfl_target",
               step, (double)t, (double)cfl, (double)run.cfl_max);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::WriteTimeSeriesRow() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().diagnostics, 0, 0, 0, 0));
  std::vector<double> row = {(double)t, (double)step, (double)dt};
  if (fluid) {
    PetscCall(fluid->MaxDivergence(&max_div));
    row.insert(row.end(), {(double)cfl, (double)norms.kinetic_energy, (double)max_div,
                           (double)fluid->pressure.last_iterations});
  }
  if (flaps) {
    double e = 0;
    const double xshift = Frame().dx;  // tips in the lab frame
    for (const Filament &f : flaps->flaps) {
      row.push_back(f.Tip()[0] + xshift);
      row.push_back(f.Tip()[1]);
      e = std::fmax(e, f.LengthError());
    }
    row.push_back(e);
    if (flap_drive.fluid && fluid) {
      const SlipReport slip = coupling->FlapSlip();
      row.push_back(slip.max);
      row.push_back(slip.tip);
      row.push_back(slip.rms);
      row.push_back((double)slip.body);
      row.push_back(slip.s);
    }
    if (flaps->spring.enabled) {
      row.push_back(flaps->TipDistance() / flaps->spring.rest);
      row.push_back(flaps->spring.lambda);
    }
  }
  if (wall) {
    PetscCall(MeasureWallSlip());
    row.push_back(wall->Displacement(t));
    row.push_back(wall->Velocity(t));
    row.push_back(wall->slip_last);
  }
  if (coupling) coupling->ColumnValues(&row);
  PetscCall(problem->ColumnValues(State(), &row));
  PetscCall(timeseries_.Row(row));
  PetscCall(PetscLogEventEnd(Events().diagnostics, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

FrameShift Simulation::Frame() const {
  FrameShift f;
  if (wall) {
    f.dx = wall->FrameShift(t);
    f.du = wall->FrameVelocity(t);
  }
  return f;
}

PetscErrorCode Simulation::WriteFields() {
  PetscFunctionBeginUser;
  // The flaps' fluid_velocity of the snapshot: u at their points now, the
  // time of the snapshot's X and velocity (U_ib of the step is u^n at X^n,
  // one step earlier). The same J u the next step's slip is measured with.
  std::vector<double> U;
  const bool coupled = flaps && fluid && flap_drive.fluid;
  if (coupled) {
    std::vector<double> xy;
    FlapPositions(*flaps, &xy);
    PetscCall(snapshot_transfer_.SetPoints(xy, FlapGroups(*flaps)));
    PetscCall(snapshot_transfer_.Interpolate(fluid->u, fluid->v, &U));
  }
  PetscCall(fields_.Write(step, t, fluid.get(), Bodies(coupled ? &U : nullptr), Frame()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::Monitor(bool force) {
  PetscFunctionBeginUser;
  if (run.monitor_interval <= 0) PetscFunctionReturn(PETSC_SUCCESS);
  if (!force && step % run.monitor_interval != 0) PetscFunctionReturn(PETSC_SUCCESS);
  if (step == last_monitor_step_) PetscFunctionReturn(PETSC_SUCCESS);
  const PetscLogDouble now = MPI_Wtime();
  const double ms = 1e3 * (now - wall_last_monitor_) / (double)(step - last_monitor_step_);
  double remaining = INFINITY;
  if (run.max_steps >= 0) remaining = (double)(run.max_steps - step);
  if (t_final_ > 0 && dt > 0) remaining = PetscMin(remaining, (double)((t_final_ - t) / dt));
  std::string extra;
  if (flaps) {
    double e = 0;
    for (const Filament &f : flaps->flaps) e = std::fmax(e, f.LengthError());
    extra = Format("  |Xs|-1 %.1e", e);
    if (flap_drive.fluid && fluid) extra += Format("  slip %.2e", coupling->FlapSlip().max);
  }
  PetscCall(PetscPrintf(comm,
                        "step %7" PetscInt_FMT "  t %10.5f  dt %.3e  CFL %.4f  KE %.6e  KSP %3" PetscInt_FMT
                        "%s  %7.3f ms/step  ETA %s\n",
                        step, (double)t, (double)dt, (double)cfl, (double)norms.kinetic_energy,
                        fluid ? fluid->pressure.last_iterations : 0, extra.c_str(), ms,
                        HumanTime(remaining * ms * 1e-3).c_str()));
  wall_last_monitor_ = now;
  last_monitor_step_ = step;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::WriteSummary(const std::string &status) {
  PetscFunctionBeginUser;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const double wall_s = MPI_Wtime() - wall_start_, loop = MPI_Wtime() - wall_loop_start_;
  JsonObject s;
  s.Add("case", run.case_name).Add("status", status);
  // How the run ended (the runners of a study skip only what reached what was asked).
  std::string ended = "";
  if (status == "completed") ended = EndReason();
  else if (status.rfind("interrupted", 0) == 0) ended = "signal";
  else if (status.rfind("failed", 0) == 0) ended = "error";
  s.Add("ended_by", ended);
  s.Add("git_revision", GitRevision()).Add("ranks", (int)size);
  const PetscInt nsteps = step - start_step_;
  s.Add("wall_time_s", wall_s).Add("loop_time_s", loop).Add("time_per_step_ms", nsteps > 0 ? 1e3 * loop / nsteps : 0.0);
  s.Add("restarted", restarted_).Add("first_step_of_this_run", (long long)start_step_);
  if (grid) {
    const StaggeredGrid &g = *grid;
    JsonObject go;
    go.Add("nx", (long long)g.nx).Add("ny", (long long)g.ny).Add("lx", (double)g.lx).Add("ly", (double)g.ly);
    go.Add("dx", (double)g.dx).Add("dy", (double)g.dy).Add("dy_max", (double)g.MaxDy());
    go.Add("y_uniform", (double)g.y_uniform).Add("ny_uniform", (long long)g.ny_uniform);
    go.Add("ny_stretched", (long long)g.ny_stretched).Add("stretch_ratio", (double)g.stretch_used);
    go.Add("refine", (double)g.refine);
    s.Add("grid", go);
  }
  s.Add("parameters", problem->Parameters());
  JsonObject ro;
  ro.Add("dt", (double)run.dt).Add("cfl_target", (double)run.cfl_target).Add("t_final", (double)t_final_);
  ro.Add("max_steps", (long long)run.max_steps);
  ro.Add("step_retries", (long long)run.step_retries).Add("steps_halved", step_halvings_);
  s.Add("run", ro);
  JsonObject fo;
  fo.Add("t", (double)t).Add("step", (long long)step).Add("dt", (double)dt).Add("cfl", (double)cfl);
  if (fluid) {
    fo.Add("kinetic_energy", (double)norms.kinetic_energy).Add("max_div", (double)max_div);
    fo.Add("pressure_iterations_last", (long long)fluid->pressure.last_iterations);
    fo.Add("pressure_iterations_mean",
           fluid->pressure.solves ? (double)fluid->pressure.total_iterations / fluid->pressure.solves : 0.0);
  }
  fo.Add("field_snapshots", (long long)fields_.Snapshots());
  s.Add("final", fo);
  // The bodies' blocks, each with the coupling's keys after the body's own.
  JsonObject wo, fo2;
  if (wall) {
    wo = wall->ToJson();
    wo.Add("kernel", kernel.Name()).Add("slip_max", wall->slip_max).Add("slip_last", wall->slip_last);
    if (wall->slip_max_after_first_period >= 0)
      wo.Add("slip_max_after_first_period", wall->slip_max_after_first_period);
    else
      wo.AddNull("slip_max_after_first_period");
  }
  if (flaps) {
    fo2.Add("count", (long long)flaps->flaps.size()).Add("points", (long long)flaps->flaps[0].Points());
    fo2.Add("gamma", flaps->flaps[0].gamma).Add("bending_damping", flaps->flaps[0].bending_damping);
    fo2.Add("base", flaps->flaps[0].base == BaseCondition::Clamped ? "clamped" : "hinged");
    fo2.Add("fluid_coupling", flap_drive.fluid && fluid != nullptr);
  }
  if (coupling) coupling->AddSummary(wall ? &wo : nullptr, flaps ? &fo2 : nullptr);
  if (wall) s.Add("wall", wo);
  if (!probes.Empty()) s.Add("probes", probes.ToJson());
  if (run.timing) {
    JsonObject to;
    PetscCall(TimingSummary(&to));
    s.Add("timing", to);
  }
  if (flaps) {
    fo2.Add("length_error_max", flap_length_error_max);
    fo2.Add("projection_iterations_max", (long long)flap_iterations_max);
    if (flaps->spring.enabled) {
      fo2.Add("tip_gap", flaps->spring.rest).Add("tip_spring_stiffness", flaps->spring.stiffness);
      fo2.Add("tip_spring_max_excess", flaps->spring.max_excess).Add("tip_spring_force_last", flaps->spring.lambda);
    }
    std::vector<double> tips;
    for (const Filament &f : flaps->flaps) {
      tips.push_back(f.Tip()[0] + Frame().dx);
      tips.push_back(f.Tip()[1]);
    }
    fo2.Add("tips_final", tips);
    s.Add("flaps", fo2);
  }
  PetscCall(problem->AddSummary(State(), &s));
  PetscCall(WriteTextFileAtomic(comm, run.output_dir + "/summary.json", s.Dump() + "\n"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The output directory: a new run refuses a directory that holds a previous
// run unless -output_overwrite; a restart needs the directory it continues.
PetscErrorCode Simulation::PrepareOutputDirectory() {
  PetscFunctionBeginUser;
  const std::string &d = run.output_dir;
  restarted_ = !run.restart.empty();
  if (restarted_) {
    PetscCheck(FileExists(d + "/timeseries.csv"), comm, kErrInput,
               "-restart: -output_dir %s holds no run to continue (no timeseries.csv)", d.c_str());
    PetscCall(lock_.Acquire(comm, d));  // before anything in it is read or changed
    if (run.restart == "latest") {
      PetscCall(ChooseLatestCheckpoint());
    } else {
      PetscCheck(FileExists(run.restart), comm, kErrInput, "-restart: no checkpoint file '%s'", run.restart.c_str());
      std::string why;
      PetscCall(VerifyCheckpoint(comm, run.restart, &why));
      PetscCheck(why.empty(), comm, kErrInput, "-restart: the checkpoint '%s' cannot be used: %s",
                 run.restart.c_str(), why.c_str());
    }
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  if (FileExists(d + "/timeseries.csv")) {
    PetscCheck(run.overwrite, comm, kErrInput,
               "-output_dir %s holds a previous run; continue it with -restart latest, or start afresh with "
               "-output_overwrite",
               d.c_str());
    PetscCall(lock_.Acquire(comm, d));  // not while another run writes there
    // Start afresh: remove what the previous run wrote (nothing else).
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    if (rank == 0)
      if (DIR *dir = opendir(d.c_str())) {
        std::vector<std::string> old;
        while (dirent *e = readdir(dir)) {
          const std::string n = e->d_name;
          if (n.rfind("fields_", 0) == 0 || n.rfind("checkpoint_", 0) == 0 || n == "fields.xmf" || n == "summary.json" ||
              n == "timeseries.csv" || n == "probes.csv" || n == "periods.csv" || n == "options_used.txt")
            old.push_back(d + "/" + n);
        }
        closedir(dir);
        for (const std::string &f : old) std::remove(f.c_str());
      }
    PetscCallMPI(MPI_Barrier(comm));
  }
  PetscCall(MakeDirectories(comm, d));
  PetscCall(lock_.Acquire(comm, d));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::ChooseLatestCheckpoint() {
  PetscFunctionBeginUser;
  const std::string &d = run.output_dir;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  // The names carry the step, zero-padded: newest last.
  std::string list;
  if (rank == 0)
    for (const std::string &f : CheckpointFiles(d)) list += f + "\n";
  list = BroadcastString(comm, list);
  std::vector<std::string> files;
  {
    std::istringstream in(list);
    for (std::string f; std::getline(in, f);) files.push_back(f);
  }
  PetscCheck(!files.empty(), comm, kErrInput, "-restart latest: no checkpoint in %s", d.c_str());
  std::vector<std::string> skipped;
  for (auto it = files.rbegin(); it != files.rend(); ++it) {
    const std::string path = d + "/" + *it;
    std::string why;
    PetscCall(VerifyCheckpoint(comm, path, &why));
    if (why.empty()) {
      run.restart = path;
      PetscFunctionReturn(PETSC_SUCCESS);
    }
    PetscCall(PetscPrintf(comm, "restart: skipping the checkpoint %s: %s\n", path.c_str(), why.c_str()));
    skipped.push_back(*it + ": " + why);
  }
  SETERRQ(comm, kErrInput, "-restart latest: no checkpoint in %s can be used (%s)", d.c_str(),
          Join(skipped, "; ").c_str());
}

PetscErrorCode Simulation::SetAsideNewerCheckpoints() {
  PetscFunctionBeginUser;
  const std::string &d = run.output_dir;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::string err, msg;
  if (rank == 0) {
    std::vector<std::string> newer;
    for (const std::string &f : CheckpointFiles(d))
      if (CheckpointStep(f) > (long)step) newer.push_back(f);
    if (!newer.empty()) {
      std::string aside = d + Format("/abandoned-%d", (int)step);
      for (int k = 2; FileExists(aside); ++k) aside = d + Format("/abandoned-%d.%d", (int)step, k);
      if (mkdir(aside.c_str(), 0775) != 0) {
        err = Format("creating '%s' failed: %s", aside.c_str(), std::strerror(errno));
      } else {
        for (const std::string &f : newer)
          if (err.empty() && std::rename((d + "/" + f).c_str(), (aside + "/" + f).c_str()) != 0)
            err = Format("moving '%s/%s' into '%s' failed: %s", d.c_str(), f.c_str(), aside.c_str(),
                         std::strerror(errno));
        (void)SyncDirectory(d);
        msg = Format("restart: from step %d, older than the newest checkpoint: the %d newer checkpoint(s) of the "
                     "abandoned run (%s ... %s) moved to %s/\n",
                     (int)step, (int)newer.size(), newer.front().c_str(), newer.back().c_str(), aside.c_str());
      }
    }
  }
  err = BroadcastString(comm, err);
  PetscCheck(err.empty(), comm, PETSC_ERR_FILE_WRITE, "%s", err.c_str());
  if (rank == 0 && !msg.empty()) PetscCall(PetscPrintf(PETSC_COMM_SELF, "%s", msg.c_str()));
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

std::vector<std::pair<std::string, Vec>> Simulation::CheckpointVecs() {
  if (!fluid) return {};
  return fluid->CheckpointVecs();
}

PetscErrorCode Simulation::CheckpointDue(bool *due) {
  PetscFunctionBeginUser;
  *due = run.checkpoint_interval > 0 && step % run.checkpoint_interval == 0;
  if (run.checkpoint_minutes > 0) {
    int late = MPI_Wtime() - last_checkpoint_wall_ >= 60.0 * run.checkpoint_minutes;
    PetscCallMPI(MPI_Bcast(&late, 1, MPI_INT, 0, comm));  // rank 0's clock decides
    *due = *due || late;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Everything an exact continuation needs; the output files' lengths, so that a
// restart continues them without duplicated or missing rows.
PetscErrorCode Simulation::WriteCheckpointNow() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().output, 0, 0, 0, 0));
  StateBag bag;
  bag.Put("meta", {(double)(grid ? grid->nx : 0), (double)(grid ? grid->ny : 0), (double)(wall ? wall->Points() : 0),
                   (double)(flaps ? flaps->flaps.size() : 0)});
  if (wall) bag.Put("wall_treatment", (double)(int)wall->options.treatment);
  bag.Put("loop", {(double)t, (double)step, (double)dt, (double)cfl, (double)next_field_time_index_});
  bag.Put("flap_stats", {flap_length_error_max, (double)flap_iterations_max});
  bag.Put("steps_halved", (double)step_halvings_);
  if (fluid) fluid->SaveState(&bag);
  if (flaps) flaps->SaveState(&bag);
  if (wall) wall->SaveState(&bag);
  if (coupling) coupling->SaveState(&bag);
  problem->SaveState(&bag);
  fields_.SaveState(&bag);
  double bytes = 0;
  PetscCall(timeseries_.Bytes(&bytes));
  bag.Put("timeseries_bytes", bytes);
  if (!probes.Empty()) {
    PetscCall(probes.Bytes(&bytes));
    bag.Put("probes_bytes", bytes);
  }
  const std::string path = run.output_dir + Format("/checkpoint_%09d.h5", (int)step);
  if (run.checkpoint_test_abort > 0 && (PetscInt)checkpoints_written_ + 1 == run.checkpoint_test_abort) {
    // Test hook: the process dies while the checkpoint is being written (the
    // temporary file exists, the rename has not happened).
    PetscCall(WriteCheckpoint(comm, path + ".partial", step, t, CheckpointVecs(), bag));
    PetscCall(RenameFile(comm, path + ".partial", path + ".tmp"));
    PetscCallMPI(MPI_Barrier(comm));
    std::_Exit(9);
  }
  PetscCall(WriteCheckpoint(comm, path, step, t, CheckpointVecs(), bag));
  checkpoints_.push_back(path);
  ++checkpoints_written_;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  while ((PetscInt)checkpoints_.size() > run.checkpoint_keep) {
    if (rank == 0) std::remove(checkpoints_.front().c_str());
    checkpoints_.erase(checkpoints_.begin());
  }
  last_checkpoint_wall_ = MPI_Wtime();
  PetscCall(PetscLogEventEnd(Events().output, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::RestartFromCheckpoint() {
  PetscFunctionBeginUser;
  StateBag bag;
  PetscCall(ReadCheckpointState(comm, run.restart, &bag));
  std::vector<double> meta, loop, fs;
  if (wall) {
    // A checkpoint of the other formulation (older ones: the immersed wall) cannot be continued.
    double tr = (double)(int)WallTreatment::Immersed;
    if (bag.Has("wall_treatment")) PetscCall(bag.Get(comm, "wall_treatment", &tr));
    const WallTreatment written = (WallTreatment)(int)tr;
    PetscCheck(written == wall->options.treatment, comm, kErrInput,
               "-restart: the checkpoint %s was written with -wall_treatment %s; this run has -wall_treatment %s: a "
               "run of one formulation cannot continue the other's (restart with the options of the run)",
               run.restart.c_str(), WallTreatmentName(written), WallTreatmentName(wall->options.treatment));
  }
  PetscCall(bag.Get(comm, "meta", &meta));
  const double expect[4] = {(double)(grid ? grid->nx : 0), (double)(grid ? grid->ny : 0),
                            (double)(wall ? wall->Points() : 0), (double)(flaps ? flaps->flaps.size() : 0)};
  for (int k = 0; k < 4; ++k)
    PetscCheck(meta[k] == expect[k], comm, kErrInput,
               "-restart: the checkpoint %s was written for a %d x %d grid with %d wall points and %d flaps; the options "
               "give %d x %d, %d and %d (restart with the options of the run)",
               run.restart.c_str(), (int)meta[0], (int)meta[1], (int)meta[2], (int)meta[3], (int)expect[0],
               (int)expect[1], (int)expect[2], (int)expect[3]);
  {
    // Checkpoints written before the flow's part of the pressure was kept
    // (the constraint coupling's) continue from the whole pressure.
    std::vector<std::string> missing;
    PetscCall(ReadCheckpointVecs(comm, run.restart, CheckpointVecs(), {"p_flow"}, &missing));
    if (!missing.empty()) {
      PetscCall(fluid->ResetFlowPressure());
      PetscCall(PetscPrintf(comm, "restart: %s has no flow part of the pressure (an older checkpoint); it starts "
                                  "from the whole pressure\n",
                            run.restart.c_str()));
    }
  }
  PetscCall(bag.Get(comm, "loop", &loop));
  t = loop[0];
  step = (PetscInt)loop[1];
  dt = loop[2];
  cfl = loop[3];
  next_field_time_index_ = (PetscInt)loop[4];
  PetscCall(bag.Get(comm, "flap_stats", &fs));
  flap_length_error_max = fs[0];
  flap_iterations_max = (PetscInt)fs[1];
  step_halvings_ = 0;
  if (bag.Has("steps_halved")) {
    double sh;
    PetscCall(bag.Get(comm, "steps_halved", &sh));
    step_halvings_ = (long long)sh;
  }
  if (fluid) PetscCall(fluid->LoadState(comm, bag));
  if (flaps) PetscCall(flaps->LoadState(comm, bag));
  if (wall) PetscCall(wall->LoadState(comm, bag));
  if (coupling) PetscCall(coupling->LoadState(comm, bag));  // after the bodies' own state
  PetscCall(problem->LoadState(comm, bag));
  PetscCall(problem->Resume(State()));
  // timeseries.csv first: it refuses options that write other columns before
  // anything else (the snapshots' index) is rewritten.
  double bytes;
  PetscCall(bag.Get(comm, "timeseries_bytes", &bytes));
  PetscCall(timeseries_.Reopen(comm, run.output_dir + "/timeseries.csv", timeseries_columns_, bytes));
  PetscCall(fields_.LoadState(comm, bag, Bodies()));
  if (!probes.Empty()) {
    PetscCall(bag.Get(comm, "probes_bytes", &bytes));
    PetscCall(probes.Reopen(run.output_dir + "/probes.csv", bytes));
  }
  PetscCall(problem->ReopenOutput(State(), bag));
  PetscCall(SetAsideNewerCheckpoints());
  PetscCall(UpdateDiagnostics());
  PetscCall(PetscPrintf(comm, "restart: continuing from %s at step %" PetscInt_FMT ", t = %g\n", run.restart.c_str(), step,
                        (double)t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Phase timings of the steps after the warm-up (the PETSc log stage "Timed
// steps"), per step, max over ranks; step-time percentiles; peak memory.
PetscErrorCode Simulation::TimingSummary(JsonObject *o) {
  PetscFunctionBeginUser;
  const PetscInt n = (PetscInt)step_times_.size();
  PetscInt nmin = n;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &nmin, 1, MPIU_INT, MPI_MIN, comm));
  o->Add("warmup_steps", (long long)run.warmup_steps).Add("timed_steps", (long long)nmin);
  if (nmin > 0) {
    std::vector<double> st = step_times_;
    std::sort(st.begin(), st.end());
    double total = 0;
    for (double x : st) total += x;
    auto pct = [&](double q) { return 1e3 * st[std::min<size_t>(st.size() - 1, (size_t)(q * st.size()))]; };
    o->Add("ms_per_step_mean", 1e3 * total / n).Add("ms_per_step_median", pct(0.5));
    o->Add("ms_per_step_p10", pct(0.1)).Add("ms_per_step_p90", pct(0.9));
    JsonObject ph;
    double sum = 0;
    for (const Phase &p : TopLevelPhases()) {
      PetscEventPerfInfo info;
      PetscCall(PetscLogEventGetPerfInfo(Events().timed, p.event, &info));
      double tmax = info.time;
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &tmax, 1, MPI_DOUBLE, MPI_MAX, comm));
      ph.Add(p.name, 1e3 * tmax / nmin);
      sum += tmax;
    }
    ph.Add("other", 1e3 * (total - sum) / nmin);
    for (const auto &p : {std::make_pair("interpolate (nested)", Events().interpolate),
                          std::make_pair("spread (nested)", Events().spread)}) {
      PetscEventPerfInfo info;
      PetscCall(PetscLogEventGetPerfInfo(Events().timed, p.second, &info));
      double tmax = info.time;
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &tmax, 1, MPI_DOUBLE, MPI_MAX, comm));
      ph.Add(p.first, 1e3 * tmax / nmin);
    }
    o->Add("phases_ms_per_step", ph);
  }
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  double rss = ru.ru_maxrss / 1024.0, rmax = rss, rsum = rss;  // MB (ru_maxrss is in kB on Linux)
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &rmax, 1, MPI_DOUBLE, MPI_MAX, comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &rsum, 1, MPI_DOUBLE, MPI_SUM, comm));
  o->Add("peak_rss_mb_max_rank", rmax).Add("peak_rss_mb_all_ranks", rsum);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::Run() {
  PetscFunctionBeginUser;
  const PetscErrorCode ierr = RunLoop();
  if (ierr) {
    // The error handler has printed the cause; leave a summary that records it
    // (every error of the loop is raised on every rank, I/O errors included).
    const char *text = nullptr;
    char *specific = nullptr;
    PetscErrorMessage(ierr, &text, &specific);
    const std::string why = specific ? specific : (text ? text : "error");
    if (timed_stage_) {
      (void)PetscLogStagePop();
      timed_stage_ = false;
    }
    (void)PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);  // the first error is the one to report
    (void)WriteSummary("failed: " + why);
    (void)PetscPopErrorHandler();
    return ierr;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Simulation::RunLoop() {
  PetscFunctionBeginUser;
  if (!restarted_) {
    InitialState init;
    init.comm = comm;
    init.dt_run = run.dt;
    init.grid = grid.get();
    init.wall = wall.get();
    if (fluid) {
      init.u = fluid->u;
      init.v = fluid->v;
      init.p = fluid->p;
    }
    init.flaps = flaps.get();
    PetscCall(problem->SetInitialCondition(init));
    PetscCall(UpdateDiagnostics());
    PetscCall(WriteTimeSeriesRow());
    if (!probes.Empty()) PetscCall(probes.Write(t, fluid->u, fluid->v, Frame()));
    if (run.initial_fields) PetscCall(WriteFields());
  }
  InstallSignalHandlers();
  wall_loop_start_ = wall_last_monitor_ = last_checkpoint_wall_ = MPI_Wtime();
  last_monitor_step_ = start_step_ = step;
  // Until the run ends, summary.json says it has not: a run killed or failed
  // later never leaves the "completed" of an earlier part.
  PetscCall(WriteSummary(Format("running: from step %d", (int)step)));

  PetscErrorCode ierr = PETSC_SUCCESS;
  while (!Finished()) {
    if (run.timing && step == run.warmup_steps && !timed_stage_) {
      PetscCall(PetscLogStagePush(Events().timed));
      timed_stage_ = true;
    }
    const double step_start = MPI_Wtime();
    PetscReal h;
    PetscCall(ChooseTimeStep(&h));
    ierr = fluid ? Advance(h) : AdvanceStructure(h);
    if (ierr) break;
    t += h;
    dt = h;
    ++step;
    PetscCall(UpdateDiagnostics());
    ierr = CheckHealth();
    if (ierr) break;
    PetscCall(problem->AfterStep(State()));
    if (!probes.Empty()) PetscCall(probes.Write(t, fluid->u, fluid->v, Frame()));
    const bool last = Finished();
    if (step % run.timeseries_interval == 0 || last) PetscCall(WriteTimeSeriesRow());
    bool snap = run.field_interval > 0 && step % run.field_interval == 0;
    if (run.field_dt > 0 && t >= next_field_time_index_ * run.field_dt * (1 - 1e-12)) {
      snap = true;
      while (t >= next_field_time_index_ * run.field_dt * (1 - 1e-12)) ++next_field_time_index_;
    }
    if (snap && t < run.field_start * (1 - 1e-12)) snap = false;
    if (snap && !(last && run.final_fields)) PetscCall(WriteFields());
    PetscCall(Monitor(last));
    if (timed_stage_) step_times_.push_back(MPI_Wtime() - step_start);
    // A signal (every rank agrees) or a due checkpoint.
    int sig = SignalReceived();
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &sig, 1, MPI_INT, MPI_MAX, comm));
    bool due;
    PetscCall(CheckpointDue(&due));
    if ((due || sig) && !last) PetscCall(WriteCheckpointNow());
    if (sig && !last) {
      interrupted_ = true;
      PetscCall(PetscPrintf(comm, "signal %d received: checkpoint written at step %" PetscInt_FMT
                                  "; continue with -restart latest\n", sig, step));
      break;
    }
  }
  if (timed_stage_) {
    PetscCall(PetscLogStagePop());
    timed_stage_ = false;
  }
  if (ierr) return ierr;  // Run() records it
  if (interrupted_) {
    PetscCall(WriteSummary(Format("interrupted: signal at step %d (t = %g); continue with -restart latest", (int)step,
                                  (double)t)));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  if (run.final_fields) PetscCall(WriteFields());
  if (run.checkpoint_final) PetscCall(WriteCheckpointNow());
  PetscCall(timeseries_.Close());
  PetscCall(WriteSummary("completed"));
  const double loop = MPI_Wtime() - wall_loop_start_;
  const PetscInt n = step - start_step_;
  PetscCall(PetscPrintf(comm,
                        "done: %" PetscInt_FMT " steps to t = %g in %.2f s (%.3f ms/step), ended by %s; summary in "
                        "%s/summary.json\n",
                        n, (double)t, loop, n ? 1e3 * loop / n : 0.0, EndReason().c_str(), run.output_dir.c_str()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// What ended a run that completed: "periodic" (the case's criterion,
// -run_until_periodic), "periods" (-periods), "t_final", "max_steps", or
// "case_length" (the case's own default length).
std::string Simulation::EndReason() const {
  if (problem->RequestsStop()) return "periodic";
  if (t_final_ > 0 && t >= t_final_ * (1 - 1e-12)) {
    if (run.periods > 0) return "periods";
    return run.t_final > 0 ? "t_final" : "case_length";
  }
  if (run.max_steps >= 0 && step >= run.max_steps) return "max_steps";
  return "unknown";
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
