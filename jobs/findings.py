"""The findings of VALIDATION.md section 6 checked on a finished sweep: prints, per case,
the range of hbar_i / hbar_i0 over the last complete period, hhat and its spread, the
left-right difference and the first periodic period, then each finding with its verdict.

    /usr/bin/python3 jobs/findings.py <sweep_dir>

Reads <sweep_dir>/<case>/summary.json and timeseries.csv (docs/OUTPUT.md). Prints only;
the verdicts go into docs/RESULTS.md by hand.
"""
import csv
import json
import math
import os
import sys


def last_period(path, T):
    # A half-written last line (a run killed mid-write) is skipped.
    rows = [r for r in csv.DictReader(open(os.path.join(path, "timeseries.csv")))
            if all(v not in (None, "") for v in r.values())]
    t = [float(r["t"]) for r in rows]
    n = int(math.floor(t[-1] / T + 1e-9))
    t0, t1 = (n - 1) * T, n * T
    sel = [r for r, ti in zip(rows, t) if t0 - 1e-9 <= ti <= t1 + 1e-9]
    return t0, sel


def mean(s, key):
    """The mean over the averaged periods, or the last period's value when the run has none."""
    v = s.get(key + "_mean")
    return v if v is not None else s[key]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    cases = []
    for name in sorted(os.listdir(root)):
        p = os.path.join(root, name)
        s_path = os.path.join(p, "summary.json")
        if not os.path.isfile(s_path):
            continue
        s = json.load(open(s_path))
        if s.get("status") != "completed" or not os.path.isfile(os.path.join(p, "timeseries.csv")):
            print("skipped %s: status %s" % (name, s.get("status")))
            continue
        alpha = s["parameters"]["inputs"]["alpha_deg"]
        H = s["wall"]["buckle_height"]
        T = s["parameters"]["derived"]["period_T"]
        t0, rows = last_period(p, T)
        ph = [(float(r["t"]) - t0) / T for r in rows]
        L = [float(r["hbar_left_norm"]) for r in rows]
        R = [float(r["hbar_right_norm"]) for r in rows]
        # Near the peaks of wall speed: phase within 1/16 of 0, 1/2 or 1.
        near = [i for i, f in enumerate(ph) if min(abs(f), abs(f - 0.5), abs(f - 1)) < 1 / 16]
        peak = max(max(L[i] for i in near), max(R[i] for i in near))
        cases.append(dict(name=name, alpha=alpha, H=H, minL=min(L), maxL=max(L), minR=min(R), maxR=max(R),
                          peak=peak, hhat=mean(s, "hhat"), hL=mean(s, "hhat_left"), hR=mean(s, "hhat_right"),
                          sL=s.get("hhat_left_std") or math.nan, sR=s.get("hhat_right_std") or math.nan,
                          first=(s.get("first_periodic_period") if (s.get("first_periodic_period") or -1) > 0 else None),
                          periods=s["periods"]))
    cases.sort(key=lambda c: (c["alpha"], c["H"]))
    print("%-16s %5s %7s %9s %9s %9s %8s %8s %6s %17s %17s %8s %6s" % (
        "case", "alpha", "H", "hhat", "hhat_L", "hhat_R", "std_L", "std_R", "L-R %",
        "hbarL/hbarL0", "hbarR/hbarR0", "peak", "first"))
    for c in cases:
        diff = 100 * abs(c["hL"] - c["hR"]) / (0.5 * (c["hL"] + c["hR"]))
        c["diff"] = diff
        print("%-16s %5g %7.4f %9.5f %9.5f %9.5f %8.4f %8.4f %6.2f %8.3f-%-8.3f %8.3f-%-8.3f %8.3f %6s" % (
            c["name"], c["alpha"], c["H"], c["hhat"], c["hL"], c["hR"], c["sL"], c["sR"], diff,
            c["minL"], c["maxL"], c["minR"], c["maxR"], c["peak"], c["first"]))
    print("\n(hhat: mean over the averaged periods; L-R %: |hhat_L - hhat_R| / their mean; ranges: the last"
          " complete period; peak: max of hbar_i/hbar_i0 within T/16 of t = 0, T/2, T; first: first period of"
          " the periodic state, None if never)")
    by = {}
    for c in cases:
        by.setdefault(c["alpha"], []).append(c)
    print("\nfindings (VALIDATION.md section 6):")
    a8 = [c for c in by.get(8, []) if c["H"] > 0]
    if a8:
        bad = [c["name"] for c in a8 if max(c["maxL"], c["maxR"]) >= 1]
        print("1. alpha 8, H > 0, hbar_i/hbar_i0 < 1 at all times: %s%s" % (
            "reproduced" if not bad else "not reproduced", "" if not bad else " (exceeded in %s)" % ", ".join(bad)))
    flat = [c for c in cases if c["H"] == 0]
    for c in flat:
        print("2. flat wall, alpha %g: hbar/hbar0 near wall-speed peaks reaches %.3f: %s" % (
            c["alpha"], c["peak"], "reproduced (> 1)" if c["peak"] > 1 else "not reproduced"))
    if by.get(8):
        seq = [c["hhat"] for c in by[8]]
        mono = all(b < a for a, b in zip(seq, seq[1:]))
        print("3. alpha 8, hhat decreasing in H: %s (%s)" % ("reproduced" if mono else "not reproduced",
                                                          ", ".join("%.4f" % v for v in seq)))
    if by.get(15):
        f = [c for c in by[15] if c["H"] == 0]
        if f:
            h0 = f[0]["hhat"]
            print("4. alpha 15, hhat relative to the flat wall: %s" % ", ".join(
                "H=%.4f %+.1f %%" % (c["H"], 100 * (c["hhat"] / h0 - 1)) for c in by[15]))
    worst = max(cases, key=lambda c: c["diff"]) if cases else None
    if worst:
        over = [c["name"] for c in cases if c["diff"] >= 6]
        print("5. left-right difference < 6 %%: largest %.2f %% (%s)%s" % (
            worst["diff"], worst["name"], "" if not over else "; >= 6 %% in %s" % ", ".join(over)))
    late = [c["name"] for c in cases if c["first"] is None or c["first"] > 10]
    print("6. periodic state (changes below the tolerance) within 10 periods: %d of %d cases%s" % (
        len(cases) - len(late), len(cases), "" if not late else "; not in %s" % ", ".join(late)))


if __name__ == "__main__":
    main()
