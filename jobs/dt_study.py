#!/usr/bin/python3
"""The time-step study of hhat (issue 29; docs/PERFORMANCE.md, "Time step").

  /usr/bin/python3 jobs/dt_study.py [--out output/dt_study] [--dt 5.2e-4] [--periods 15] [--first 5]
                                    [--cases 8:12,8:6,15:12,15:6] [--factors 1,0.5,0.25,0.99,1.01]
                                    [--jobs 2] [--continue P] [--table-only] [-- extra options for every run]

For each case (alpha in degrees : 1/H, from petsc-options/sweep/retina_a<alpha>_H<n>.opts)
and each factor f, one run at dt * f on 1 rank (jobs/run_case.sh: a finished
run is left alone, an interrupted one continued from its checkpoint), --jobs
runs at a time. Then, per case, hhat over periods --first .. --periods (mean of
the period values, with its standard error), the Richardson limit from dt,
dt/2 and dt/4 (the observed order p = log2((h1 - h2) / (h2 - h4)) where the
differences have one sign and p lies in (0.5, 4), else first order, p = 1), each
run's change against that limit (where the differences change sign or the
second lies within the noise floor, or without one within its standard
error, no limit: the changes are against dt/4), and the noise floor: the spread (max - min)
of hhat over dt * {0.99, 1, 1.01} relative to their mean. Judged within one state: each
run's flaps' state is named (hbar / hbar_0: lift and lie, or below their initial height;
which flap lies lower where hhat_L and hhat_R differ by more than 1 %), and where dt, dt/2
and dt/4 end in different states no limit is extrapolated (a run's change is then given
against dt/4 only where it shares dt/4's state). With --continue P each case's dt run's
end state (its last checkpoint, at the end of period --periods) is continued P periods at
dt, dt/2 and dt/4 (<out>/continued/; a change of -dt is accepted at a period's end): the
same analysis over periods --periods + 1 .. --periods + P, within the state the dt run
reached (a case that holds more than one state, 15 deg, H = 1/6, ends in either from rest
under a 1 % change of dt). A run that has not
reached --periods is shown as not finished and left out. The table is printed
and written to <out>/dt_study.md.
"""
import argparse
import csv
import json
import math
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_dir(out, alpha, n, dt):
    return os.path.join(out, "a%s_H%s_dt%.4g" % (alpha, n, dt))


def period_mean(d, first, last):
    path = os.path.join(d, "periods.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        v = [float(r["hhat"]) for r in csv.DictReader(f) if first <= int(r["period"]) <= last]
    if len(v) < 2:
        return None
    return statistics.mean(v), statistics.stdev(v) / math.sqrt(len(v)), len(v)


def flap_state(d, first, last):
    """The flaps' state over periods first .. last: (text, label). The text gives hbar / hbar_0 of
    both flaps and hhat_L - hhat_R; the label names the state: lift and lie (hbar / hbar_0 above and
    below 1), below their initial height, or above it, and which flap lies lower where their hhat
    differ by more than 1 % (a case can hold more than one such state: 15 deg, H = 1/6)."""
    try:
        with open(os.path.join(d, "summary.json")) as f:
            T = json.load(f)["parameters"]["derived"]["period_T"]
        with open(os.path.join(d, "timeseries.csv")) as f:
            v = [float(r[c]) for r in csv.DictReader(f) if (first - 1) * T <= float(r["t"]) <= last * T
                 for c in ("hbar_left_norm", "hbar_right_norm")]
        with open(os.path.join(d, "periods.csv")) as f:
            rows = [r for r in csv.DictReader(f) if first <= int(r["period"]) <= last]
        hl = statistics.mean(float(r["hhat_left"]) for r in rows)
        hr = statistics.mean(float(r["hhat_right"]) for r in rows)
    except (OSError, KeyError, ValueError, statistics.StatisticsError):
        return "-", None
    if not v:
        return "-", None
    lo, hi = min(v), max(v)
    state = "lift and lie" if lo < 1 < hi else ("below their initial height" if hi <= 1 else "above it")
    asym = 2 * (hl - hr) / (hl + hr)
    side = "L < R" if asym < -0.01 else ("L > R" if asym > 0.01 else "L = R")
    return "%.2f-%.2f, %s; hhat_L - hhat_R %+.1f %%" % (lo, hi, state, 100 * asym), "%s, %s" % (state, side)


def richardson(h1, h2, h4):
    """The limit and order from hhat at dt, dt/2, dt/4."""
    d1, d2 = h1 - h2, h2 - h4
    p = 1.0
    if d1 * d2 > 0:
        q = math.log(d1 / d2) / math.log(2)
        if 0.5 < q < 4:
            p = q
    return h4 - d2 / (2 ** p - 1), p


def continued_dir(out, alpha, n, dt):
    return os.path.join(out, "continued", "a%s_H%s_dt%.4g" % (alpha, n, dt))


def run_all(todo, jobs, env):
    """Runs the (command, log) pairs, jobs at a time (log None: the command's own)."""
    running, failed, stop = [], 0, []

    def forward(signum, frame):
        """A stop (SIGTERM, SIGINT) goes on to the running runs, which checkpoint and stop."""
        stop.append(signum)
        for p, _ in running:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)

    old = {s: signal.signal(s, forward) for s in (signal.SIGTERM, signal.SIGINT)}
    t0 = time.time()
    while (todo and not stop) or running:
        while todo and not stop and len(running) < jobs:
            cmd, log = todo.pop(0)
            d = cmd[cmd.index("-output_dir") + 1] if "-output_dir" in cmd else cmd[2]
            i = cmd.index("-dt")
            print("dt_study: %s (dt %s)" % (os.path.relpath(d, os.path.dirname(os.path.dirname(d))), cmd[i + 1]),
                  flush=True)
            out = open(log, "a") if log else subprocess.DEVNULL
            running.append((subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT), d))
        time.sleep(2)
        for p, d in [x for x in running if x[0].poll() is not None]:
            running.remove((p, d))
            if p.returncode == 3 and not stop:
                sys.exit("dt_study: a run was stopped by a signal; run again to continue")
            if p.returncode != 0:
                failed += 1
                print("dt_study: %s failed (status %d; its .log)" % (d, p.returncode), flush=True)
    for sig, handler in old.items():
        signal.signal(sig, handler)
    if stop:
        print("dt_study: stopped by a signal, the runs with checkpoints; run the same command again to continue",
              flush=True)
        sys.exit(3)
    print("dt_study: runs done in %.0f s%s" % (time.time() - t0, ", %d failed" % failed if failed else ""))


def continue_jobs(a, cases):
    """The continuation of each case's dt run from its end (a change of -dt is accepted at a period's
    end) at dt, dt / 2, dt / 4 for --continue periods; a finished one is left alone, an interrupted
    one continued from its checkpoint."""
    todo = []
    for alpha, n in cases:
        src = run_dir(a.out, alpha, n, a.dt)
        m = period_mean(src, a.first, a.periods)
        ck = sorted(f for f in os.listdir(src) if f.startswith("checkpoint_")) if os.path.isdir(src) else []
        if not m or m[2] < a.periods - a.first + 1 or not ck:
            print("dt_study: %s has not finished: nothing to continue" % src, flush=True)
            continue
        for f in (1, 0.5, 0.25):
            d = continued_dir(a.out, alpha, n, a.dt * f)
            done = period_mean(d, a.periods + 1, a.periods + a.continue_periods)
            if done and done[2] == a.continue_periods:
                continue
            if not os.path.isdir(d):
                os.makedirs(d)
                for name in ["timeseries.csv", "periods.csv", "summary.json", "options_used.txt", ck[-1]]:
                    if os.path.exists(os.path.join(src, name)):
                        shutil.copy(os.path.join(src, name), d)
            opts = os.path.join("petsc-options", "sweep", "retina_a%s_H%s.opts" % (alpha, n))
            todo.append(([os.path.join(ROOT, "jobs", "mpirun_stop_safe.sh"), "-n", "1", os.path.abspath(a.app),
                          "-options_file", opts, "-output_dir", os.path.abspath(d), "-restart", "latest",
                          "-dt", "%.6g" % (a.dt * f), "-periods", str(a.periods + a.continue_periods),
                          "-run_until_periodic", "false", "-run_average_periods", str(a.continue_periods),
                          "-io_field_dt", "0", "-io_timeseries_interval", "10", "-io_checkpoint_minutes", "10",
                          "-run_monitor_interval", "0"] + a.extra, os.path.abspath(d) + ".log"))
    return todo


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="output/dt_study")
    ap.add_argument("--app", default=os.path.join(ROOT, "build/app/retinaflaps"))
    ap.add_argument("--dt", type=float, default=5.2e-4)
    ap.add_argument("--periods", type=int, default=15)
    ap.add_argument("--first", type=int, default=5)
    ap.add_argument("--cases", default="8:12,8:6,15:12,15:6")
    ap.add_argument("--factors", default="1,0.5,0.25,0.99,1.01")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--continue", dest="continue_periods", type=int, default=0,
                    help="then continue each dt run's end state this many periods at dt, dt/2, dt/4 (0: not)")
    ap.add_argument("--table-only", action="store_true", help="only the table of the runs already made")
    ap.add_argument("extra", nargs="*", help="options for every run (after --)")
    a = ap.parse_args()
    if a.jobs < 1:
        ap.error("--jobs must be at least 1 (got %d)" % a.jobs)
    cases = [tuple(c.split(":")) for c in a.cases.split(",")]
    if any(len(c) != 2 for c in cases):
        ap.error("--cases is a list of alpha:1/H, e.g. 8:12,15:6 (got %s)" % a.cases)
    try:
        factors = [float(f) for f in a.factors.split(",")]
    except ValueError:
        ap.error("--factors is a list of numbers, e.g. 1,0.5,0.25 (got %s)" % a.factors)
    if any(not f > 0 for f in factors):
        ap.error("--factors must be positive (got %s)" % a.factors)
    os.makedirs(a.out, exist_ok=True)
    if not a.table_only:
        todo = []
        for alpha, n in cases:
            opts = os.path.join("petsc-options", "sweep", "retina_a%s_H%s.opts" % (alpha, n))
            if not os.path.exists(os.path.join(ROOT, opts)):
                sys.exit("dt_study: no case file %s (cases are alpha:1/H of the sweep)" % opts)
            for f in factors:
                dt = a.dt * f
                todo.append([os.path.join(ROOT, "jobs", "run_case.sh"), opts, os.path.abspath(run_dir(a.out, alpha, n, dt)),
                             "1", "-dt", "%.6g" % dt, "-periods", str(a.periods), "-run_until_periodic", "false",
                             "-run_average_periods", str(a.periods - a.first + 1), "-io_field_dt", "0",
                             "-io_timeseries_interval", "10", "-io_checkpoint_minutes", "10",
                             "-run_monitor_interval", "0"] + a.extra)
        run_all([(cmd, None) for cmd in todo], a.jobs, dict(os.environ, RF_APP=os.path.abspath(a.app)))
    def table(facs, dirf, first, last):
        lines = ["| alpha | H | dt | periods | hhat | standard error | change vs the dt -> 0 limit (or dt / 4) "
                 "| hbar/hbar_0, flaps |",
                 "|---|---|---|---|---|---|---|---|"]
        notes = []
        for alpha, n in cases:
            got = {}
            for f in facs:
                m = period_mean(dirf(alpha, n, a.dt * f), first, last)
                if m and m[2] < last - first + 1:  # not finished: shown, left out of the analysis
                    lines.append("| %s | 1/%s | %.4g | %d-%d (%d) of %d-%d | %.5f | %.5f | (not finished) | |"
                                 % (alpha, n, a.dt * f, first, first + m[2] - 1, m[2], first, last,
                                    m[0], m[1]))
                elif m:
                    got[f] = m
            states = {f: flap_state(dirf(alpha, n, a.dt * f), first, last) for f in got}
            limit = None
            triple = all(f in got for f in (1, 0.5, 0.25))
            if triple and len({states[f][1] for f in (1, 0.5, 0.25)}) > 1:
                # Judged within one state only: runs in different states are not a sequence in dt.
                notes.append("alpha %s, H = 1/%s: dt, dt / 2, dt / 4 end in different states (%s): no limit extrapolated; "
                             "each run's change against dt / 4 only where it is in dt / 4's state"
                             % (alpha, n, "; ".join("%.4g: %s" % (a.dt * f, states[f][1]) for f in (1, 0.5, 0.25))))
                limit = got[0.25][0]
            elif triple:
                (h1, e1, _), (h2, e2, _), (h4, e4, _) = got[1], got[0.5], got[0.25]
                d1, d2 = h1 - h2, h2 - h4
                # What a difference is judged against: the noise floor where it was
                # measured (the spread under a 1 % change of dt, which the slow
                # modulations common to the runs leave out), else the standard errors.
                floor3 = [got[f][0] for f in (0.99, 1, 1.01) if f in got]
                noise = (max(floor3) - min(floor3)) if len(floor3) == 3 else math.hypot(e2, e4)
                if d1 * d2 > 0 and abs(d2) > noise:
                    limit, p = richardson(h1, h2, h4)
                    notes.append("alpha %s, H = 1/%s: limit %.5f (order %.2f)" % (alpha, n, limit, p))
                else:
                    # The differences change sign or lie within their standard
                    # errors: no extrapolation; changes against the smallest dt.
                    limit = h4
                    notes.append("alpha %s, H = 1/%s: the differences (%+.2f %% +- %.2f %%, %+.2f %% +- %.2f %%) are not "
                                 "monotone or within the noise: no limit extrapolated, changes against "
                                 "dt / 4" % (alpha, n, 100 * d1 / h2, 100 * math.hypot(e1, e2) / h2, 100 * d2 / h4,
                                              100 * math.hypot(e2, e4) / h4))
            for f in sorted(got, reverse=True):
                mean, se, k = got[f]
                same = 0.25 not in states or states[f][1] == states[0.25][1]
                ch = "%+.2f %%" % (100 * (mean / limit - 1)) if limit and same else ("other state" if limit else "-")
                lines.append("| %s | 1/%s | %.4g | %d-%d (%d) | %.5f | %.5f (%.2f %%) | %s | %s |"
                             % (alpha, n, a.dt * f, first, first + k - 1, k, mean, se, 100 * se / mean, ch,
                                states[f][0]))
            floor = [got[f][0] for f in (0.99, 1, 1.01) if f in got]
            if len(floor) == 3 and len({states[f][1] for f in (0.99, 1, 1.01)}) > 1:
                notes.append("alpha %s, H = 1/%s: dt x 0.99, 1, 1.01 end in different states (%s): hhat %s"
                             % (alpha, n, "; ".join(states[f][1] for f in (0.99, 1, 1.01)),
                                ", ".join("%.5f" % got[f][0] for f in (0.99, 1, 1.01))))
            elif len(floor) == 3:
                notes.append("alpha %s, H = 1/%s: noise floor (dt x 0.99, 1, 1.01) %.2f %%"
                             % (alpha, n, 100 * (max(floor) - min(floor)) / statistics.mean(floor)))
        return lines, notes

    lines, notes = table(factors, lambda al, n, dt: run_dir(a.out, al, n, dt), a.first, a.periods)
    if a.continue_periods > 0:
        if not a.table_only:
            run_all(continue_jobs(a, cases), a.jobs, dict(os.environ))
        cl, cn = table([f for f in (1, 0.5, 0.25) if f in factors],
                       lambda al, n, dt: continued_dir(a.out, al, n, dt), a.periods + 1, a.periods + a.continue_periods)
        lines += ["", "Within one state: the dt run's state at the end of period %d continued %d periods at dt, "
                  "dt / 2, dt / 4 (means of periods %d-%d):" % (a.periods, a.continue_periods, a.periods + 1,
                                                               a.periods + a.continue_periods), ""] + cl
        notes += cn
    text = "\n".join(lines + [""] + notes) + "\n"
    print(text, end="")
    with open(os.path.join(a.out, "dt_study.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    import script_errors  # the script's own directory is on sys.path
    script_errors.run("dt_study", main)
