#!/usr/bin/python3
"""Benchmark of the retina case on the paper's grid (docs/PERFORMANCE.md).

Runs the H = 1/12, alpha = 8 deg case for a fixed number of steps after a
warm-up, on 1 and 2 ranks, with each pressure solver, repeated, and after each
retina run the flow solver alone on the same grid (the Taylor-Green vortex of
petsc-options/taylor_green_paper_grid.opts, the same dt, steps, solver and ranks,
its exact-solution errors, a verification diagnostic, computed only at the end):
the baseline of the same run on the same machine. Prints the wall
time per step and its ratio to the baseline (median and spread over the repeats), the share of each phase
(PETSc log events of the steps after the warm-up) beside the baseline's, the
retina step without its immersed part against the baseline, pressure iterations per
step, peak memory per rank, and the derived cost of one period and of the whole
H x alpha sweep. It prints figures and asserts nothing.

  /usr/bin/python3 tests/bench/benchmark.py [--steps 1000] [--warmup 1000] [--repeats 3]
      [--ranks 1,2] [--solvers boomeramg,fft,gamg] [--dt 5.2e-4] [--periods 10]
      [--extra "-pressure_pc_hypre_boomeramg_coarsen_type Falgout"] [--refine 1.5] [--json out.json]

Solvers: boomeramg (the code's default, tuned: lib/cases/case.cpp), fft (-pressure_fft)
and gamg (-pressure_pc_type gamg, PETSc's algebraic multigrid).
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")
# Each solver named explicitly: the retina case files choose the FFT solver.
SOLVERS = {"boomeramg": ["-pressure_fft", "false"], "fft": ["-pressure_fft", "true"],
           "gamg": ["-pressure_fft", "false", "-pressure_pc_type", "gamg"]}
# Steps per period of the three saccade amplitudes at dt (T = 2 pi A / L).
PERIOD = {8: 2.6318945069571624, 12: 3.9478417604357434, 15: 4.934802200544679}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--app", default=os.path.join(ROOT, "build", "app", "retinaflaps"))
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--warmup", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--ranks", default="1,2")
    p.add_argument("--solvers", default="boomeramg,fft")
    p.add_argument("--dt", type=float, default=5.2e-4)
    p.add_argument("--case", default="petsc-options/retina_H12_a8.opts",
                   help="the retina case file (petsc-options/retina_H12_a8_paper_scheme.opts: the paper's scheme)")
    p.add_argument("--periods", type=int, default=10, help="periods per case in the sweep estimate")
    p.add_argument("--json", help="also write the raw results here")
    p.add_argument("--extra", default="", help="further options for every run, e.g. a BoomerAMG setting")
    p.add_argument("--refine", type=float, default=1.0,
                   help="-grid_refine of the retina run and of its baseline (the flaps' points scale with it)")
    a = p.parse_args()
    work = tempfile.mkdtemp(prefix="rf-bench-")
    results = []
    try:
        for solver in a.solvers.split(","):
            for ranks in [int(r) for r in a.ranks.split(",")]:
                runs = []
                for rep in range(a.repeats):
                    out = os.path.join(work, "%s_%d_%d" % (solver, ranks, rep))
                    cmd = ["mpirun", "-n", str(ranks), a.app, "-options_file", a.case,
                           "-dt", str(a.dt), "-periods", "0", "-max_steps", str(a.warmup + a.steps),
                           "-run_timing", "-run_warmup_steps", str(a.warmup), "-io_field_dt", "0",
                           "-io_initial_fields", "0", "-io_final_fields", "0", "-run_monitor_interval", "0",
                           "-output_dir", out, "-grid_refine", repr(a.refine)] + SOLVERS[solver] + a.extra.split()
                    r = subprocess.run(cmd, cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                    if r.returncode != 0:
                        print(r.stdout[-2000:])
                        sys.exit("benchmark run failed: " + " ".join(cmd))
                    s = json.load(open(os.path.join(out, "summary.json")))
                    # The baseline: the flow solver alone on the same grid, right after.
                    bout = out + "_flow"
                    bcmd = ["mpirun", "-n", str(ranks), a.app, "-options_file",
                            "petsc-options/taylor_green_paper_grid.opts", "-dt", str(a.dt),
                            "-max_steps", str(a.warmup + a.steps), "-io_timeseries_interval", str(a.warmup + a.steps),
                            "-run_timing", "-run_warmup_steps", str(a.warmup), "-io_field_dt", "0",
                            "-io_initial_fields", "0", "-io_final_fields", "0", "-run_monitor_interval", "0",
                            "-output_dir", bout] + ["-grid_refine", repr(a.refine)] + SOLVERS[solver]
                    r = subprocess.run(bcmd, cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                       text=True)
                    if r.returncode != 0:
                        print(r.stdout[-2000:])
                        sys.exit("baseline run failed: " + " ".join(bcmd))
                    s["baseline"] = json.load(open(os.path.join(bout, "summary.json")))["timing"]
                    runs.append(s)
                    print("  %-9s %d rank(s), repeat %d: %.3f ms/step, flow alone %.3f ms/step (ratio %.2f)"
                          % (solver, ranks, rep + 1, s["timing"]["ms_per_step_mean"], s["baseline"]["ms_per_step_mean"],
                             s["timing"]["ms_per_step_mean"] / s["baseline"]["ms_per_step_mean"]), flush=True)
                results.append((solver, ranks, runs))
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print("\n%s (H = 1/12, alpha = 8 deg, paper's grid 360 x 76 refined %g), dt = %g, %d steps after %d warm-up steps, "
          "%d repeats%s" % (a.case, a.refine, a.dt, a.steps, a.warmup, a.repeats,
                            (", extra options: " + a.extra) if a.extra else ""))
    print("%-10s %5s %10s %18s %10s %8s %10s %10s %12s %12s" % ("solver", "ranks", "ms/step", "spread (min-max)",
                                                            "flow alone", "ratio", "p-its/step", "RSS/rank",
                                                            "period (s)", "sweep (h)"))
    base = {}
    for solver, ranks, runs in results:
        ms = [r["timing"]["ms_per_step_mean"] for r in runs]
        med = statistics.median(ms)
        its = statistics.median(r["final"]["pressure_iterations_mean"] for r in runs)
        rss = max(r["timing"]["peak_rss_mb_max_rank"] for r in runs)
        per = PERIOD[8] / a.dt * med / 1e3
        sweep = sum(5 * a.periods * PERIOD[al] / a.dt for al in (8, 12, 15)) * med / 1e3 / 3600
        base.setdefault(solver, {})[ranks] = med
        base_ms = statistics.median(r["baseline"]["ms_per_step_mean"] for r in runs)
        ratio = statistics.median(r["timing"]["ms_per_step_mean"] / r["baseline"]["ms_per_step_mean"] for r in runs)
        print("%-10s %5d %10.3f %8.3f - %-7.3f %10.3f %8.2f %10.2f %8.1f MB %12.1f %12.2f"
              % (solver, ranks, med, min(ms), max(ms), base_ms, ratio, its, rss, per, sweep))
        c = runs[0].get("flaps", {}).get("constraint")
        if c:
            print("%16s constraint solve (first repeat, whole run): %.2f Poisson solves, %.2f GMRES iterations, "
                  "%.2f Newton iterations per step" % ("", c["poisson_solves_per_step"], c["gmres_per_step"],
                                                       c["newton_per_step"]))
    print("\n(ratio: median over the repeats of the retina step over the flow solver's step measured right after it;")
    print(" sweep: 15 cases x %d periods, one case after another at the per-step cost above)" % a.periods)
    for solver, by in base.items():
        if 1 in by and 2 in by:
            print("%s: parallel efficiency on 2 ranks %.0f %%" % (solver, 100 * by[1] / (2 * by[2])))
    print("\nphase shares (ms per step, median over repeats; interpolate/spread are nested in the phases;")
    print(" 'flow' the baseline of the same runs; constraint_fields the constraint's products and the forces'")
    print(" exact solve, each a spreading, a projection with an exact Poisson solve and an interpolation):")
    names = list(results[0][2][0]["timing"]["phases_ms_per_step"].keys())
    print("%-22s" % "phase" + "".join("%14s%10s" % ("%s/%d" % (s, r), "flow") for s, r, _ in results))

    def med(runs, timing, n):  # timing(r): the retina run's timing block, or its baseline's
        return statistics.median(timing(r)["phases_ms_per_step"].get(n, 0.0) for r in runs)

    for n in names:
        row = "%-22s" % n
        for _, _, runs in results:
            row += "%14.3f%10.3f" % (med(runs, lambda r: r["timing"], n), med(runs, lambda r: r["baseline"], n))
        print(row)
    # The retina step without its immersed part: what the ratio would be if the
    # flaps' step, the constraint's algebra and its fields cost nothing ('other'
    # keeps the constraint's GMRES bookkeeping, so this bounds it from above).
    immersed = ("flap_solve", "constraint", "constraint_fields")

    def immersed_ms(r):
        return sum(r["timing"]["phases_ms_per_step"].get(n, 0.0) for n in immersed)

    print("\nthe retina step without its immersed part (%s), against the flow alone:" % " + ".join(immersed))
    for solver, ranks, runs in results:
        imm = statistics.median(immersed_ms(r) for r in runs)
        rest = statistics.median(r["timing"]["ms_per_step_mean"] - immersed_ms(r) for r in runs)
        ratio = statistics.median((r["timing"]["ms_per_step_mean"] - immersed_ms(r)) / r["baseline"]["ms_per_step_mean"] for r in runs)
        print("  %-9s %d rank(s): immersed part %.3f ms, the rest %.3f ms = %.2f times the flow alone"
              % (solver, ranks, imm, rest, ratio))
    if a.json:
        with open(a.json, "w") as f:
            json.dump([{"solver": s, "ranks": r, "timing": [x["timing"] for x in runs],
                        "baseline": [x["baseline"] for x in runs]} for s, r, runs in results], f, indent=1)


if __name__ == "__main__":
    main()
