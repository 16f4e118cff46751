#!/usr/bin/python3
"""Two sweeps side by side, case by case: hhat of each, the change from the second to the
first, and each one's left-right difference, as a Markdown table (docs/RESULTS.md, "The
default formulation against the paper's scheme").

    /usr/bin/python3 jobs/compare_sweeps.py <results.csv A> <results.csv B> [--labels A,B]

Each file is jobs/postprocess.py's results.csv of a sweep (one row per case: alpha_deg,
H, status, hhat, hhat_left, hhat_right, hhat_left_std, hhat_right_std, ...). Cases are
matched by alpha and H; a case missing or not completed in either is listed as such.
Prints only.
"""
import argparse
import csv
import math
import sys


def read(path):
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            try:
                key = (round(float(r["alpha_deg"]), 6), round(float(r["H"]), 6))
            except (KeyError, ValueError):
                sys.exit("compare_sweeps: %s is not a results.csv of jobs/postprocess.py" % path)
            rows[key] = r
    return rows


def value(r, k):
    try:
        v = float(r[k])
    except (KeyError, ValueError, TypeError):
        return math.nan
    return v


def fraction(h):
    n = round(1 / h) if h > 0 else 0
    return "0" if h == 0 else ("1/%d" % n if abs(1 / n - h) < 1e-6 else "%.4g" % h)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--labels", default="A,B")
    args = ap.parse_args()
    la, lb = args.labels.split(",")
    A, B = read(args.a), read(args.b)
    print("| alpha | H | hhat, %s | hhat, %s | %s against %s | (hhat_L - hhat_R) / hhat, %s | (hhat_L - hhat_R) / hhat, %s |"
          % (la, lb, la, lb, la, lb))
    print("|---|---|---|---|---|---|---|")
    changes = []
    for key in sorted(set(A) | set(B)):
        ra, rb = A.get(key), B.get(key)
        cells = []
        for r in (ra, rb):
            ok = r is not None and r.get("status") == "completed"
            cells.append(r if ok else None)
        ha = value(cells[0], "hhat") if cells[0] else math.nan
        hb = value(cells[1], "hhat") if cells[1] else math.nan

        def asym(r):
            if r is None:
                return "-"
            h, l, rr = value(r, "hhat"), value(r, "hhat_left"), value(r, "hhat_right")
            return "%+.1f %%" % (100 * (l - rr) / h) if h > 0 else "-"

        ch = "%+.2f %%" % (100 * (ha / hb - 1)) if math.isfinite(ha) and math.isfinite(hb) and hb > 0 else "-"
        if ch != "-":
            changes.append(100 * (ha / hb - 1))
        print("| %g | %s | %s | %s | %s | %s | %s |"
              % (key[0], fraction(key[1]), "%.4f" % ha if math.isfinite(ha) else "not completed",
                 "%.4f" % hb if math.isfinite(hb) else "not completed", ch, asym(cells[0]), asym(cells[1])))
    if changes:
        print("\n%s against %s: %+.2f %% to %+.2f %%, mean %+.2f %% over %d cases"
              % (la, lb, min(changes), max(changes), sum(changes) / len(changes), len(changes)))


if __name__ == "__main__":
    import script_errors  # the script's own directory is on sys.path
    script_errors.run("compare_sweeps", main)
