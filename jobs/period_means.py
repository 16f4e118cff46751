#!/usr/bin/python3
"""hhat of runs as means over their periods, with standard errors, and the
convergence of a grid sequence (issue 26's study; docs/RESULTS.md).

  /usr/bin/python3 jobs/period_means.py [--first 5] [--ratio 1.5] <run_dir> [<run_dir> ...]

For each run directory (its periods.csv): the periods from --first on, the mean
of hhat_left, hhat_right and hhat over them and the standard error of each mean
(sample standard deviation of the period values / sqrt(n)). With two or more
runs, given from the coarsest grid to the finest, refined by --ratio each: the
relative differences of consecutive means with their standard errors, and, with
three, the observed order p = log(|d1| / |d2|) / log(ratio).
"""
import argparse
import csv
import math
import os
import statistics
import sys


def means(run, first):
    with open(os.path.join(run, "periods.csv")) as f:
        rows = [r for r in csv.DictReader(f) if int(r["period"]) >= first]
    out = {"n": len(rows), "periods": (rows[0]["period"], rows[-1]["period"]) if rows else ("-", "-")}
    for k in ("hhat_left", "hhat_right", "hhat"):
        v = [float(r[k]) for r in rows]
        out[k] = (statistics.mean(v) if v else float("nan"),
                  statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan"))
    out["slip_max"] = max((float(r["flap_slip_max"]) for r in rows), default=float("nan"))
    out["excess_max"] = max((float(r["tip_excess_max"]) for r in rows), default=float("nan"))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--first", type=int, default=5, help="first period of the means (default 5)")
    p.add_argument("--ratio", type=float, default=1.5, help="refinement ratio between consecutive runs")
    p.add_argument("runs", nargs="+")
    a = p.parse_args()
    if not a.ratio > 1:
        p.error("--ratio must exceed 1 (got %g)" % a.ratio)
    res = []
    print("| run | periods | hhat_L | hhat_R | hhat | flaps' largest slip | tip excess |")
    print("|---|---|---|---|---|---|---|")
    for run in a.runs:
        if not os.path.exists(os.path.join(run, "periods.csv")):
            sys.exit("%s: no periods.csv" % run)
        m = means(run, a.first)
        res.append(m)
        print("| %s | %s-%s (%d) | %.5f +- %.5f | %.5f +- %.5f | %.5f +- %.5f | %.2e | %.2f %% |"
              % (os.path.basename(os.path.normpath(run)), m["periods"][0], m["periods"][1], m["n"],
                 *m["hhat_left"], *m["hhat_right"], *m["hhat"], m["slip_max"], 100 * m["excess_max"]))
    if len(res) >= 2:
        print()
        d = []
        for k in range(len(res) - 1):
            (m0, e0), (m1, e1) = res[k]["hhat"], res[k + 1]["hhat"]
            rel, se = (m1 - m0) / m0, math.hypot(e0, e1) / m0
            d.append(rel)
            print("hhat(%s) - hhat(%s): %+.2f %% +- %.2f %% (standard error)"
                  % (os.path.basename(os.path.normpath(a.runs[k + 1])), os.path.basename(os.path.normpath(a.runs[k])),
                     100 * rel, 100 * se))
        if len(d) >= 2 and d[1] != 0:
            print("observed order: %.2f (ratio %g)" % (math.log(abs(d[0] / d[1])) / math.log(a.ratio), a.ratio))


if __name__ == "__main__":
    import script_errors  # the script's own directory is on sys.path
    script_errors.run("period_means", main)
