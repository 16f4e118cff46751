"""Helpers for the tests that run the application (used by tests/*/*.py).

Every driver takes --app (the executable), --mpiexec and --workdir; each run
gets its own output directory under --workdir, created fresh.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")


# The coarse retina case of the regression, rank-independence and restart
# tests: the production case (H = 1/12, alpha = 8 deg) on the grid 0.75 times
# the paper's, dt = 5e-4, without progress lines, with the paper's scheme
# (the immersed wall, 120 points per flap, the feedback's default gains).
# A time-series row every step (the case's default: 10). Each test adds its run
# length, its Poisson tolerance and its output.
RETINA_COARSE = ["-case", "retina", "-alpha_deg", "8", "-buckle_height", "0.08333333333333333",
                 "-grid_refine", "0.75", "-dt", "5e-4", "-run_monitor_interval", "0", "-wall_treatment", "immersed",
                 "-io_timeseries_interval", "1"]
# The same case with the default formulation (the wall as the boundary, the
# constraint coupling, 24 points per flap on this grid) and the code's
# pressure solver (BoomerAMG with Jacobi smoothing, the flow's defaults of
# lib/cases/case.cpp).
RETINA_COARSE_CONSTRAINT = ["-case", "retina", "-alpha_deg", "8", "-buckle_height", "0.08333333333333333",
                            "-grid_refine", "0.75", "-dt", "5e-4", "-run_monitor_interval", "0",
                            "-io_timeseries_interval", "1"]


def parse_args(extra=None):
    p = argparse.ArgumentParser()
    p.add_argument("--app", required=True)
    p.add_argument("--mpiexec", default="mpiexec")
    p.add_argument("--workdir", required=True)
    if extra:
        extra(p)
    a = p.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    return a


class Failures:
    """Collects failed checks; exit() ends the test with the right status."""

    def __init__(self):
        self.n = 0

    def check(self, cond, what):
        print(("ok    " if cond else "FAIL  ") + what, flush=True)
        if not cond:
            self.n += 1

    def exit(self):
        print("%d failure(s)" % self.n)
        sys.exit(1 if self.n else 0)


def run(args, name, opts, ranks=1, expect_ok=True, fresh=True):
    """Runs the app with opts (a list) into workdir/name (emptied first unless
    fresh is False: a -restart continues there); returns (status, output, outdir)."""
    out = os.path.join(args.workdir, name)
    if fresh:
        shutil.rmtree(out, ignore_errors=True)
    cmd = [args.app] + opts + ["-output_dir", out]  # unused options are an error by default
    if ranks > 1:
        cmd = [args.mpiexec, "-n", str(ranks)] + cmd
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=ENV, text=True, timeout=1800)
    if expect_ok and p.returncode != 0:
        print(p.stdout)
        raise SystemExit("run %s failed with status %d: %s" % (name, p.returncode, " ".join(cmd)))
    return p.returncode, p.stdout, out


def summary(outdir):
    with open(os.path.join(outdir, "summary.json")) as f:
        return json.load(f)


def orders(errors, ratio):
    return [math.log(errors[k] / errors[k + 1]) / math.log(ratio) for k in range(len(errors) - 1)]


def compare_stored(F, got, ref_path, update):
    """The end state of a regression run against its stored numbers: 1e-7 absolute on every key but the
    kinetic energy, 1e-6 relative on it. With update, stores got instead and ends the test."""
    if update:
        with open(ref_path, "w") as f:
            json.dump(got, f, indent=1, sort_keys=True)
        print("stored", got)
        raise SystemExit(0)
    with open(ref_path) as f:
        ref = json.load(f)
    for k, v in ref.items():
        if k == "kinetic_energy":
            F.check(abs(got[k] / v - 1) <= 1e-6, "%s: %.12g vs stored %.12g (relative 1e-6)" % (k, got[k], v))
        else:
            F.check(abs(got[k] - v) <= 1e-7, "%s: %.12g vs stored %.12g (absolute 1e-7)" % (k, got[k], v))


def read_csv(path):
    """Returns (header, rows) with rows as lists of floats."""
    with open(path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    rows = [[float(x) for x in ln.split(",")] for ln in lines[1:] if ln]
    return header, rows
