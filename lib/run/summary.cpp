// summary.json: what the run was, how it ended, its timings (docs/OUTPUT.md).
#include "run/simulation.hpp"

#include <sys/resource.h>

#include <algorithm>

#include "core/log_events.hpp"

namespace rf {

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
    fo2.Add("gamma", flaps->flaps[0].gamma).Add("bending_damping", flaps->flaps[0].bending_damping)
        .Add("time_order", flaps->flaps[0].time_order);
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

}  // namespace rf
