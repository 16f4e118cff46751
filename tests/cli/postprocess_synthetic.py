"""jobs/postprocess.py on a small synthetic sweep (no run of the application).

Builds, in a temporary directory, six cases (alpha 8 and 15 deg, H = 0, 1/12, 1/6)
with summary.json, timeseries.csv, periods.csv and 20 HDF5 snapshots covering
2.375 periods, a broken case (partial summary.json, status "failed: ..."), a
directory without summary.json and a convergence directory; runs the script on
them and checks: exit status 0, every figure written as a non-trivial PNG,
results.csv (one row per case, sorted by alpha then H, the mean hhat values, the
last-period ones where the means are missing, the broken case with its status),
results.md, the snapshot chosen for a phase, and that an empty sweep, a missing
directory and a file are one error line with status 1, writing nothing. Then jobs/findings.py on the same sweep: its verdicts on the
synthetic curves (known by construction) and that it skips the broken case.

Usage: /usr/bin/python3 tests/cli/postprocess_synthetic.py [--workdir DIR] [--app X] [--mpiexec Y]
(--app and --mpiexec, passed by the project's test driver, are ignored).
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, "jobs", "postprocess.py")
PYTHON = "/usr/bin/python3"
ALPHAS = (8.0, 15.0)
HS = (0.0, 1.0 / 12.0, 1.0 / 6.0)
PERIOD = {8.0: 2.6318945069571624, 15.0: 1.9}
HBAR0 = 0.263
NX, NY = 60, 25
N_SNAPSHOTS = 20  # at k T / 8: t_max = 2.375 T, last complete period [T, 2T]
N_ROWS = 300
NO_MEANS = (15.0, 1.0 / 6.0)  # this case's summary has only the last period's values
PNGS = ("fig3_snapshots_alpha8.png", "fig4_snapshots_alpha15.png", "fig5_hbar_alpha8.png",
        "fig6_hbar_alpha15.png", "fig7_hhat_vs_H.png", "fig7_hhat_normalised_vs_H.png", "convergence.png")
TS_COLUMNS = ("t", "step", "dt", "cfl", "kinetic_energy", "max_div", "pressure_its", "tip_x_left", "tip_y_left",
              "tip_x_right", "tip_y_right", "flap_length_error", "flap_slip", "tip_distance_ratio",
              "tip_spring_force", "wall_displacement", "wall_velocity", "wall_slip", "hbar_left", "hbar_right",
              "hbar_left_norm", "hbar_right_norm")
BROKEN_STATUS = "failed: non-finite velocity at step 123"


class Failures:
    """Collects failed checks; exit() ends the test with the right status."""

    def __init__(self):
        self.n = 0

    def check(self, cond, what):
        print(("ok    " if cond else "FAIL  ") + what, flush=True)
        if not cond:
            self.n += 1
        return cond

    def exit(self):
        print("%d failure(s)" % self.n)
        sys.exit(1 if self.n else 0)


# --------------------------------------------------------------------------- expected values

def expected(alpha, H):
    """The summary's hhat values of a synthetic case (decreasing with H)."""
    mean_l = 0.26 - 0.40 * H - 0.001 * alpha
    mean_r = 0.27 - 0.45 * H - 0.001 * alpha
    last_l, last_r = mean_l + 0.003, mean_r - 0.002
    return {"mean_l": mean_l, "mean_r": mean_r, "last_l": last_l, "last_r": last_r,
            "std_l": 0.002 + 0.01 * H, "std_r": 0.001 + 0.02 * H}


def expected_row(alpha, H):
    """The results.csv values of a synthetic case (means unless the case has none)."""
    e = expected(alpha, H)
    means = (alpha, H) != NO_MEANS
    left, right = (e["mean_l"], e["mean_r"]) if means else (e["last_l"], e["last_r"])
    row = {"alpha_deg": alpha, "H": H, "hhat_left": left, "hhat_right": right, "hhat": 0.5 * (left + right),
           "hhat_left_normalised": left / HBAR0, "hhat_right_normalised": right / HBAR0,
           "reynolds": 128.0 + alpha, "period_T": PERIOD[alpha], "periods": 2.0}
    if means:
        row.update(hhat_left_std=e["std_l"], hhat_right_std=e["std_r"])
    return row


# --------------------------------------------------------------------------- synthetic case files

def summary(alpha, H, nx=NX, ny=NY, refine=1, dt=1e-3, H_values=None):
    e = expected(alpha, H) if H_values is None else H_values
    s = {"case": "retina", "status": "completed",
         "grid": {"nx": nx, "ny": ny, "lx": 6.0, "ly": 2.5, "refine": refine},
         "parameters": {"inputs": {"alpha_deg": alpha},
                        "derived": {"period_T": PERIOD[alpha], "reynolds": 128.0 + alpha, "gamma": 0.05}},
         "run": {"dt": dt}, "wall": {"buckle_height": H},
         "hhat_left": e["last_l"], "hhat_right": e["last_r"], "hhat": 0.5 * (e["last_l"] + e["last_r"]),
         "hhat_left_normalised": e["last_l"] / HBAR0, "hhat_right_normalised": e["last_r"] / HBAR0,
         "periods": 2, "periodic": True, "hbar_left0": HBAR0, "hbar_right0": HBAR0}
    if (alpha, H) != NO_MEANS:
        ml, mr = e["mean_l"], e["mean_r"]
        s.update(average_periods=1, hhat_left_mean=ml, hhat_right_mean=mr, hhat_mean=0.5 * (ml + mr),
                 hhat_left_std=e["std_l"], hhat_right_std=e["std_r"], hhat_left_mean_normalised=ml / HBAR0,
                 hhat_right_mean_normalised=mr / HBAR0, hhat_mean_normalised=0.5 * (ml + mr) / HBAR0)
    else:
        s.update(average_periods=0, hhat_left_mean=None)
    return s


def write_json(path, data):
    with open(path, "w") as f:
        json.dump(data, f, indent=2)


def grid():
    """Uniform x faces on [0, 6]; y faces uniform to 1.5 then stretched to 2.5."""
    xf = np.linspace(0.0, 6.0, NX + 1)
    yu = np.linspace(0.0, 1.5, 21)
    ys = 1.5 + (2.5 - 1.5) * (np.geomspace(1.0, 3.0, NY - 20 + 1) - 1.0) / 2.0
    yf = np.concatenate([yu, ys[1:]])
    return xf, yf, 0.5 * (xf[1:] + xf[:-1]), 0.5 * (yf[1:] + yf[:-1])


def bodies(t, T, H):
    """Wall (60 points) and flaps (20 points each) at time t."""
    d = 0.3 * math.sin(2 * math.pi * t / T)
    xw = np.linspace(0.05, 5.95, 60) + d
    wall = np.column_stack([xw, 0.1 + H * np.exp(-((xw - 3.0 - d) / 0.35) ** 2)])
    s = np.linspace(0.0, 0.6, 20)
    flaps = {}
    for name, xb, sign in (("flap_left", 2.4, 1.0), ("flap_right", 3.6, -1.0)):
        theta = math.radians(60 + 20 * math.sin(2 * math.pi * t / T)) + 0.8 * s
        x = xb + d + sign * s * np.cos(theta)
        y = 0.1 + s * np.sin(theta)
        flaps[name] = np.column_stack([x, y])
    return wall, flaps


def write_snapshot(path, k, t, T, H):
    xf, yf, xc, yc = grid()
    X, Y = np.meshgrid(xc, yc)
    ph = 2 * math.pi * t / T
    psi = math.sin(ph) * Y + 0.3 * np.exp(-((X - 2.8) ** 2 + (Y - 0.6) ** 2) / 0.1) \
        - 0.3 * np.exp(-((X - 3.3) ** 2 + (Y - 0.5) ** 2) / 0.08)
    u = np.gradient(psi, yc, axis=0)
    v = -np.gradient(psi, xc, axis=1)
    p = 3.0 * math.cos(ph) * np.exp(-((X - 3.0) ** 2 + (Y - 0.4) ** 2) / 0.4) * np.cos(X - 3.0) - 1.0 * Y
    p -= p.mean()
    wall, flaps = bodies(t, T, H)
    with h5py.File(path, "w") as h:
        h.attrs["time"], h.attrs["step"], h.attrs["index"] = t, 100 * k, k
        h["p"], h["vorticity"] = p, np.gradient(v, xc, axis=1) - np.gradient(u, yc, axis=0)
        h["velocity"] = np.stack([u, v, np.zeros_like(u)], axis=-1)
        for name, a in (("x_centre", xc), ("y_centre", yc), ("x_face", xf), ("y_face", yf)):
            h["coordinates/" + name] = a
        h["bodies/wall/X"] = wall
        for name, X in flaps.items():
            h["bodies/%s/X" % name] = X


def write_timeseries(path, T, H, truncate=False):
    t = np.linspace(0.0, 2.4 * T, N_ROWS)
    ph = 2 * math.pi * t / T
    cols = {c: np.zeros_like(t) for c in TS_COLUMNS}
    cols.update(t=t, step=np.arange(N_ROWS) * 5.0, dt=np.full_like(t, 1e-3), wall_displacement=0.3 * np.sin(ph),
                wall_velocity=np.cos(ph), hbar_left_norm=1.0 - 1.5 * H - 0.3 * np.sin(ph),
                hbar_right_norm=1.0 - 1.2 * H + 0.3 * np.sin(ph + 0.5))
    cols["hbar_left"], cols["hbar_right"] = HBAR0 * cols["hbar_left_norm"], HBAR0 * cols["hbar_right_norm"]
    cols["flap_slip"][0] = math.nan
    with open(path, "w") as f:
        f.write(",".join(TS_COLUMNS) + "\n")
        for k in range(N_ROWS):
            f.write(",".join("%.12g" % cols[c][k] for c in TS_COLUMNS) + "\n")
        if truncate:
            f.write("%.12g,%d,0.001,0.0" % (2.41 * T, 5 * N_ROWS))  # a half-written last line


def write_periods(path, alpha, H):
    e = expected(alpha, H)
    with open(path, "w") as f:
        f.write("period,t_end,hhat_left,hhat_right,hhat,hhat_left_normalised,hhat_right_normalised,"
                "change_left,change_right,periodic,flap_slip_max,tip_excess_max\n")
        for k in (1, 2):
            l, r = e["mean_l"], e["mean_r"]
            f.write("%d,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,nan,nan,%d,0.1,0.001\n"
                    % (k, k * PERIOD[alpha], l, r, 0.5 * (l + r), l / HBAR0, r / HBAR0, k - 1))


def make_case(path, alpha, H):
    os.makedirs(path)
    T = PERIOD[alpha]
    write_json(os.path.join(path, "summary.json"), summary(alpha, H))
    write_timeseries(os.path.join(path, "timeseries.csv"), T, H, truncate=(alpha == 8.0 and H > 0.1))
    write_periods(os.path.join(path, "periods.csv"), alpha, H)
    for k in range(N_SNAPSHOTS):
        write_snapshot(os.path.join(path, "fields_%06d.h5" % k), k, k * T / 8.0, T, H)


def make_sweep(root):
    sweep = os.path.join(root, "sweep")
    # directory names deliberately do not match the parameters (these come from summary.json)
    for n, (alpha, H) in enumerate((a, h) for a in ALPHAS for h in HS):
        make_case(os.path.join(sweep, "case%d" % n), alpha, H)
    broken = os.path.join(sweep, "broken")
    os.makedirs(broken)
    write_json(os.path.join(broken, "summary.json"), {"status": BROKEN_STATUS,
                                                      "parameters": {"inputs": {"alpha_deg": 12.0}},
                                                      "wall": {"buckle_height": 1.0 / 12.0}})
    os.makedirs(os.path.join(sweep, "no_summary"))
    write_timeseries(os.path.join(sweep, "no_summary", "timeseries.csv"), 2.0, 0.0)
    return sweep


def make_convergence(root):
    conv = os.path.join(root, "conv")
    for k, (refine, dt) in enumerate(((1, 1e-3), (2, 1e-3), (3, 1e-3), (1, 5e-4), (1, 2.5e-4))):
        path = os.path.join(conv, "run%d" % k)
        os.makedirs(path)
        e = expected(8.0, 1.0 / 12.0)
        shift = 0.004 / refine + 2.0 * dt
        e = {key: val + shift for key, val in e.items()}
        write_json(os.path.join(path, "summary.json"),
                   summary(8.0, 1.0 / 12.0, nx=NX * refine, ny=NY * refine, refine=refine, dt=dt, H_values=e))
    os.makedirs(os.path.join(conv, "failed"))
    write_json(os.path.join(conv, "failed", "summary.json"), {"status": "failed: diverged"})
    return conv


# --------------------------------------------------------------------------- checks

def run_script(args):
    p = subprocess.run([PYTHON, SCRIPT] + args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=300)
    return p.returncode, p.stdout


def check_pngs(F, out):
    for name in PNGS:
        path = os.path.join(out, name)
        ok = os.path.isfile(path)
        head = open(path, "rb").read(8) if ok else b""
        size = os.path.getsize(path) if ok else 0
        F.check(ok and head == b"\x89PNG\r\n\x1a\n" and size > 10000,
                "%s exists and is a PNG of %d bytes (> 10 kB)" % (name, size))


def close(a, b):
    return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-6


def as_float(s):
    try:
        return float(s)
    except ValueError:
        return math.nan


def check_results_csv(F, out):
    path = os.path.join(out, "results.csv")
    if not F.check(os.path.isfile(path), "results.csv exists"):
        return
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    F.check(len(rows) == 7, "results.csv has 7 rows, 6 cases and the broken one (got %d)" % len(rows))
    order = [(a, h) for a in ALPHAS for h in HS]
    valid = [r for r in rows if r.get("status") == "completed"]
    got_order = [(as_float(r["alpha_deg"]), as_float(r["H"])) for r in valid]
    F.check(len(valid) == 6 and all(close(a, b) and close(c, d) for (a, c), (b, d) in zip(got_order, order)),
            "the 6 completed cases sorted by alpha then H: %s" % got_order)
    for r, (alpha, H) in zip(valid, order):
        exp = expected_row(alpha, H)
        bad = [k for k, v in exp.items() if not close(as_float(r.get(k, "nan")), v)]
        if (alpha, H) == NO_MEANS:
            bad += [k for k in ("hhat_left_std", "hhat_right_std") if r.get(k) != ""]
        F.check(not bad, "alpha=%g H=%.4f: values as expected%s" % (alpha, H, "" if not bad else
                                                                    " (wrong: %s)" % bad))
    broken = [r for r in rows if r.get("status") == BROKEN_STATUS]
    F.check(len(broken) == 1 and broken[0]["hhat_left"] == "" and close(as_float(broken[0]["alpha_deg"]), 12.0),
            "the broken case is listed with status '%s' and no hhat" % BROKEN_STATUS)
    F.check([r["status"] for r in rows].index(BROKEN_STATUS) == 3, "the broken case (alpha 12) sorts between 8 and 15")


def check_results_md(F, out):
    path = os.path.join(out, "results.md")
    text = open(path).read() if os.path.isfile(path) else ""
    table = [ln for ln in text.splitlines() if ln.startswith("|")]
    F.check(len(table) == 9 and "| alpha_deg |" in table[0] and BROKEN_STATUS in text,
            "results.md has a table header, separator and 7 rows (%d table lines)" % len(table))
    e = expected_row(8.0, 1.0 / 12.0)
    F.check("%.4f" % e["hhat_left"] in text, "results.md shows hhat_left with 4 decimals (%.4f)" % e["hhat_left"])


def check_output(F, text):
    F.check("H=1/12 t/T=1/8 -> fields_000009.h5" in text,
            "alpha 8, H = 1/12, t/T = 1/8 uses fields_000009.h5 (t = 9T/8, last complete period [T, 2T])")
    F.check("no_summary" in text and "skipped" in text, "the directory without summary.json is reported as skipped")
    F.check("files written:" in text and text.count(".png") >= len(PNGS), "the files written are listed")
    F.check("Traceback" not in text and "error" not in text.lower(), "no traceback or error in the output")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--workdir")
    p.add_argument("--app")
    p.add_argument("--mpiexec")
    a = p.parse_args()
    F = Failures()
    if a.workdir:
        root = os.path.join(os.path.abspath(a.workdir), "postprocess_synthetic")
        shutil.rmtree(root, ignore_errors=True)
        os.makedirs(root)
        tmp = None
    else:
        tmp = tempfile.TemporaryDirectory()
        root = tmp.name
    sweep, conv, out = make_sweep(root), make_convergence(root), os.path.join(root, "figures")
    status, text = run_script([sweep, "--out", out, "--convergence", conv])
    print(text)
    F.check(status == 0, "postprocess.py exits with status 0 (got %d)" % status)
    check_output(F, text)
    check_pngs(F, out)
    check_results_csv(F, out)
    check_results_md(F, out)
    # jobs/findings.py on the same sweep: the synthetic hhat decreases with H (finding 3 holds),
    # hbar/hbar0 = 1 - 1.5 H + 0.3 sin exceeds 1 for every H < 0.2 (finding 1 fails, finding 2 holds).
    p = subprocess.run([PYTHON, os.path.join(REPO, "jobs", "findings.py"), sweep], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    print(p.stdout)
    F.check(p.returncode == 0, "findings.py exits with status 0 (got %d)" % p.returncode)
    F.check("3. alpha 8, hhat decreasing in H: reproduced" in p.stdout, "findings.py: finding 3 reproduced")
    F.check("1. alpha 8, H > 0, hbar_i/hbar_i0 < 1 at all times: not reproduced" in p.stdout,
            "findings.py: finding 1 not reproduced")
    F.check(re.search(r"2\. flat wall, alpha 8: .* reproduced \(> 1\)", p.stdout) is not None,
            "findings.py: finding 2 reproduced at alpha 8")
    F.check("skipped broken" in p.stdout, "findings.py skips the broken case")
    # jobs/compare_sweeps.py: the sweep's results.csv against a copy whose first completed
    # case has hhat 1.25 times larger: that case -20.00 %, every other +0.00 %.
    src = os.path.join(out, "results.csv")
    with open(src) as f:
        rows = list(csv.DictReader(f))
    first = next(r for r in rows if r["status"] == "completed")
    first["hhat"] = "%.12g" % (1.25 * float(first["hhat"]))
    other = os.path.join(root, "results_other.csv")
    with open(other, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    p = subprocess.run([PYTHON, os.path.join(REPO, "jobs", "compare_sweeps.py"), src, other, "--labels", "a,b"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    print(p.stdout)
    completed = sum(r["status"] == "completed" for r in rows)
    F.check(p.returncode == 0, "compare_sweeps.py exits with status 0 (got %d)" % p.returncode)
    table = "\n".join(line for line in p.stdout.splitlines() if line.startswith("| "))
    F.check(table.count("-20.00 %") == 1 and table.count("+0.00 %") == completed - 1,
            "compare_sweeps.py: one case -20.00 %%, the %d others +0.00 %%" % (completed - 1))
    F.check("mean %+.2f %% over %d cases" % (-20.0 / completed, completed) in p.stdout,
            "compare_sweeps.py: the mean change over the %d completed cases" % completed)
    empty = os.path.join(root, "empty")
    os.makedirs(empty)
    status, text = run_script([empty])
    F.check(status == 1 and "postprocess: error: no case runs in" in text and "Traceback" not in text
            and not os.path.exists(os.path.join(empty, "figures")),
            "an empty sweep: status 1, one error line, no figures directory (got %d: %s)" % (status, text.strip()[-200:]))
    for bad, why in ((os.path.join(root, "missing"), "does not exist"),
                     (os.path.join(root, "sweep", "case0", "summary.json"), "is not a directory")):
        status, text = run_script([bad])
        F.check(status == 1 and why in text and "Traceback" not in text,
                "postprocess on a path that %s: status 1, one error line (got %d: %s)" % (why, status, text.strip()[-200:]))
    if tmp is not None:
        tmp.cleanup()
    F.exit()


if __name__ == "__main__":
    main()
