"""The findings of VALIDATION.md section 6 checked on a finished sweep: prints, per case,
the range of hbar_i / hbar_i0 over the last complete period, hhat and its spread, the
left-right difference and the first periodic period, then each finding with its verdict.

    /usr/bin/python3 jobs/findings.py <sweep_dir>

Reads <sweep_dir>/<case>/summary.json and timeseries.csv (docs/OUTPUT.md). Prints only;
the verdicts go into docs/RESULTS.md by hand.
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import postprocess as pp  # noqa: E402  (the sweep reader and the hhat / last-period helpers)


def main():
    if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    cases = []
    for case in pp.read_sweep_or_exit("findings", sys.argv[1]):
        if case.status != "completed":
            print("skipped %s: status %s" % (case.name, case.status))
            continue
        last = pp.last_period(case)
        if isinstance(last, str):
            print("skipped %s: %s" % (case.name, last))
            continue
        t0, t, L, R = last
        ph = (t - t0) / case.T
        # Near the peaks of wall speed: phase within 1/16 of 0, 1/2 or 1.
        near = np.minimum(np.minimum(np.abs(ph), np.abs(ph - 0.5)), np.abs(ph - 1)) < 1 / 16
        v = pp.hhat_values(case.summary)
        first = case.summary.get("first_periodic_period")
        cases.append(dict(name=case.name, alpha=case.alpha, H=case.H, minL=L.min(), maxL=L.max(), minR=R.min(),
                          maxR=R.max(), peak=max(L[near].max(), R[near].max()), hhat=v["both"], hL=v["left"],
                          hR=v["right"], sL=v["left_std"], sR=v["right_std"],
                          first=first if (first or -1) > 0 else None))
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
    if len(by.get(8, [])) >= 2:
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
    import script_errors  # the script's own directory is on sys.path
    script_errors.run("findings", main)
