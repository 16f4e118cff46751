#include "run/simulation.hpp"

#include "core/log_events.hpp"

#include "core/signals.hpp"

namespace rf {

Simulation::~Simulation() {
  for (StepStart &s : step_starts_)
    for (Vec &v : s.vecs) (void)VecDestroy(&v);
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
  const auto vecs = fluid->StepVecs();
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
  const auto vecs = fluid->StepVecs();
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

}  // namespace rf
