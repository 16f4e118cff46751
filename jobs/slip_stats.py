"""Statistics of the flaps' slip in finished retina runs, as docs/VERIFICATION.md
quotes them: per run (and with --per-period, per period of the wall motion), over the steps
after the first N periods, the largest slip over the flaps' points at each step -- median,
mean, 99th percentile, maximum, the share of steps above the target -- where those steps
lie (next to a clamp, at a free end, elsewhere), the wall's largest slip, the tip spring's
largest excess.

    /usr/bin/python3 jobs/slip_stats.py [--after-periods N] [--per-period] [--target 0.01]
                                        [--near 0.1] <run_dir> [<run_dir> ...]
    /usr/bin/python3 jobs/slip_stats.py --gains [--after-periods N] <run_dir> [<run_dir> ...]

With --gains it prints instead the table of jobs/gain_study.sh, one line per run (the runs
sorted by their gains): beta1, beta2, the largest slip's median, mean and max, the free
ends' median, the RMS slip's median and mean, the wall's largest slip, and, from
periods.csv, the last completed period's tip excess and hhat_L, hhat_R.

Reads <run_dir>/timeseries.csv and summary.json (docs/OUTPUT.md). summary.json is written
when a run ends; a restarted run still going has that of its previous part, which gives
the period, and a half-written last line of timeseries.csv is left out. The statistics are over the
rows of timeseries.csv: per step only when the run wrote every step
(-io_timeseries_interval 1); another interval is named on stderr. Prints only.
"""
import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import postprocess as pp  # noqa: E402  (the CSV and JSON readers of the sweep's post-processing)


def read_run(d):
    """The columns of d/timeseries.csv (a half-written last line dropped), d/summary.json's
    period T and the summary itself."""
    path = os.path.join(d, "timeseries.csv")
    if not os.path.isfile(path):
        raise ValueError("%s: no timeseries.csv" % d)
    cols = pp.read_columns(path)
    if not cols or len(cols["t"]) == 0:
        raise ValueError("%s has no rows" % path)
    summary, why = pp.load_json(os.path.join(d, "summary.json"))
    if summary is None:
        raise ValueError("%s/summary.json: %s" % (d, why))
    T = pp.dig(summary, "parameters", "derived", "period_T")
    if not isinstance(T, (int, float)) or not T > 0:
        raise ValueError("%s/summary.json has no parameters.derived.period_T (not a retina run?)" % d)
    return cols, float(T), summary


def periods_of(cols, T):
    """The period each row of the time series belongs to: that its step ends in, ceil(t / T);
    half a step's tolerance puts the row at t = k T (to rounding) in period k."""
    return np.ceil((cols["t"] - 0.5 * cols["dt"]) / T)


def stats(cols, mask, target, near):
    """The figures of one set of rows (a dict; None if the set is empty)."""
    if not mask.any():
        return None
    s = cols["flap_slip"][mask]
    where = cols["flap_slip_s"][mask] if "flap_slip_s" in cols else np.full(s.shape, math.nan)
    big = s > target
    out = {
        "rows": int(mask.sum()),
        "median": float(np.median(s)),
        "mean": float(s.mean()),
        "p99": float(np.percentile(s, 99)),
        "max": float(s.max()),
        "above": float(big.mean()),
        "clamp": int((big & (where < near)).sum()),
        "free_end": int((big & (where > 1 - near)).sum()),
        "elsewhere": int((big & (where >= near) & (where <= 1 - near)).sum()),
        "wall_max": float(cols["wall_slip"][mask].max()) if "wall_slip" in cols else math.nan,
        "excess_max": float(cols["tip_distance_ratio"][mask].max() - 1) if "tip_distance_ratio" in cols else math.nan,
    }
    return out


HEADER = ("| run | periods | rows | slip median | mean | p99 | max | steps above target | (clamp, free end, "
          "elsewhere) | wall slip max | tip excess max |")


def line(name, label, r):
    return "| %s | %s | %d | %.4f | %.4f | %.4f | %.4f | %.2f %% | (%d, %d, %d) | %.4f | %.4f |" % (
        name, label, r["rows"], r["median"], r["mean"], r["p99"], r["max"], 100 * r["above"], r["clamp"],
        r["free_end"], r["elsewhere"], r["wall_max"], r["excess_max"])


GAIN_HEADER = ("| beta1 | beta2 | flap slip: median, mean, max | free ends: median | RMS: median, mean | wall slip: max"
               " | tip excess | hhat_L, hhat_R (last period) |")


def gain_line(d, after_periods):
    """The gain study's line of run d, and its sort key (beta1, beta2); ValueError when d
    has no usable rows or no completed period."""
    cols, T, summary = read_run(d)
    if summary.get("status") != "completed":
        raise ValueError("%s: the run is not completed (%s)" % (d, str(summary.get("status", "no status"))[:60]))
    b1 = pp.dig(summary, "parameters", "flaps", "beta1")
    b2 = pp.dig(summary, "parameters", "flaps", "beta2")
    if not isinstance(b1, (int, float)) or not isinstance(b2, (int, float)):
        raise ValueError("%s/summary.json has no parameters.flaps.beta1 and beta2" % d)
    missing = [c for c in ("flap_slip", "flap_slip_tip", "flap_slip_rms", "wall_slip") if c not in cols]
    if missing:
        raise ValueError("%s/timeseries.csv has no column %s" % (d, ", ".join(missing)))
    m = periods_of(cols, T) > after_periods
    if not m.any():
        raise ValueError("%s: no rows after period %d" % (d, after_periods))
    per = os.path.join(d, "periods.csv")
    p = pp.read_columns(per) if os.path.isfile(per) else {}
    if not p or len(p.get("hhat_left", [])) == 0:
        raise ValueError("%s: no completed period in periods.csv" % d)
    slip, tip, rms, wall = (cols[c][m] for c in ("flap_slip", "flap_slip_tip", "flap_slip_rms", "wall_slip"))
    text = "| %g | %g | %.3f, %.3f, %.2f | %.3f | %.4f, %.4f | %.3f | %.2f %% | %.4f, %.4f |" % (
        b1, b2, np.median(slip), slip.mean(), slip.max(), np.median(tip), np.median(rms), rms.mean(), wall.max(),
        100 * p["tip_excess_max"][-1], p["hhat_left"][-1], p["hhat_right"][-1])
    return (abs(b1), abs(b2)), text


def gain_table(runs, after_periods):
    """Prints the gain study's table; returns the number of runs left out."""
    print(GAIN_HEADER)
    print("|" + "---|" * (GAIN_HEADER.count("|") - 1))
    lines, failed = [], 0
    for d in runs:
        try:
            lines.append(gain_line(d, after_periods))
        except (OSError, ValueError, KeyError) as e:
            print(e, file=sys.stderr)  # the messages name the run
            failed += 1
    for _, text in sorted(lines):
        print(text)
    return failed


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", metavar="run_dir")
    p.add_argument("--after-periods", type=int, default=1,
                   help="leave out the rows of the first N periods (default 1: the start from rest)")
    p.add_argument("--per-period", action="store_true", help="one line per period as well")
    p.add_argument("--target", type=float, default=0.01, help="slip counted as above the target (default 0.01)")
    p.add_argument("--near", type=float, default=0.1,
                   help="arclength from a clamp or a free end counted as next to it (default 0.1)")
    p.add_argument("--gains", action="store_true", help="the table of jobs/gain_study.sh instead")
    a = p.parse_args(argv)
    if a.after_periods < 0 or not 0 < a.near < 0.5 or a.target <= 0:
        p.error("--after-periods must be >= 0, --near in (0, 0.5) and --target > 0")
    if a.gains:
        return 1 if gain_table(a.runs, a.after_periods) else 0
    print(HEADER)
    print("|" + "---|" * (HEADER.count("|") - 1))
    failed = 0
    for d in a.runs:
        name = os.path.basename(os.path.normpath(d))
        try:
            cols, T, _ = read_run(d)
        except (OSError, ValueError, KeyError) as e:
            print("%s: %s" % (d, e), file=sys.stderr)
            failed += 1
            continue
        steps = cols["step"]
        interval = int(np.median(np.diff(steps))) if len(steps) > 1 else 1
        if interval != 1:
            print("%s: timeseries.csv holds every %d-th step: the figures are over those rows only" % (name, interval),
                  file=sys.stderr)
        period = periods_of(cols, T)
        mask = period > a.after_periods
        r = stats(cols, mask, a.target, a.near)
        last = int(period.max())
        if r is None:
            print("%s: no rows after period %d (the run reaches period %d)" % (name, a.after_periods, last),
                  file=sys.stderr)
            failed += 1
            continue
        print(line(name, "%d-%d" % (a.after_periods + 1, last), r))
        if a.per_period:
            for k in range(a.after_periods + 1, last + 1):
                rk = stats(cols, period == k, a.target, a.near)
                if rk is not None:
                    print(line(name, "%d" % k, rk))
    return 1 if failed else 0


if __name__ == "__main__":
    import script_errors  # the script's own directory is on sys.path
    script_errors.run("slip_stats", main)
