// The output directory, checkpoints and restarts of the simulation
// (run/simulation.hpp, io/checkpoint.hpp; docs/OUTPUT.md).
#include "run/simulation.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/log_events.hpp"

namespace rf {
namespace {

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

}  // namespace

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

namespace {
// The bag's name of an identity value: "identity" and the option's name (the
// label's first word; the bag's index holds no spaces).
std::string IdentityKey(const std::string &label) { return "identity" + label.substr(0, label.find(' ')); }
}  // namespace

std::vector<std::pair<std::string, double>> Simulation::RunIdentity() const {
  std::vector<std::pair<std::string, double>> id;
  problem->Identity(&id);
  if (grid) {
    const GridSpec &g = grid_spec;
    id.insert(id.begin(), {{"-grid_lx", g.lx}, {"-grid_ly", g.ly}, {"-grid_nx", (double)g.nx},
                           {"-grid_y_uniform", g.y_uniform}, {"-grid_ny_uniform", (double)g.ny_uniform},
                           {"-grid_stretch_ratio", g.stretch_ratio}, {"-grid_refine", g.refine}});
  }
  if (problem->HasImmersedBoundary()) id.push_back({"-ib_kernel (4: peskin4, 3: roma3)", kernel.type == KernelType::Peskin4 ? 4.0 : 3.0});
  return id;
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
  for (const auto &[name, value] : RunIdentity()) bag.Put(IdentityKey(name), value);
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
  {
    // The physics and the discretisation must be the checkpoint's (checkpoints
    // written before 2026-12-24 carry no identity and are not checked).
    std::vector<std::string> differ;
    for (const auto &[name, value] : RunIdentity()) {
      if (!bag.Has(IdentityKey(name))) continue;
      double was;
      PetscCall(bag.Get(comm, IdentityKey(name), &was));
      if (!(std::fabs(was - value) <= 1e-12 * std::fmax(std::fabs(was), std::fabs(value))))
        differ.push_back(Format("%s %.10g (the checkpoint's: %.10g)", name.c_str(), value, was));
    }
    PetscCheck(differ.empty(), comm, kErrInput,
               "-restart: the checkpoint %s was written for another run: %s; a restart continues the same run (give "
               "the options of the run, or start afresh with -output_overwrite)",
               run.restart.c_str(), Join(differ, ", ").c_str());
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
    // (the constraint coupling's) continue from the whole pressure; those
    // without the pressure solves' last solutions (written before they were
    // kept, or with another -pressure_guess_history) start the guesses anew.
    std::vector<std::string> missing;
    if (fluid) PetscCall(fluid->PrepareLoad(comm, bag));
    PetscCall(ReadCheckpointVecs(comm, run.restart, CheckpointVecs(),
                                 fluid ? fluid->OptionalCheckpointVecs() : std::vector<std::string>{}, &missing));
    if (fluid) fluid->FinishLoad(missing);
    if (std::find(missing.begin(), missing.end(), "p_flow") != missing.end()) {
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

}  // namespace rf
