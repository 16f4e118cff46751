#!/usr/bin/python3
"""The buckle's point spacing (-wall_spacing, in dx) with the wall as the
boundary: the wall and its H = L/12 buckle alone (case stokes_layer on the
paper's full grid, no flaps), alpha = 8 deg, from rest to t = T/2 (the wall at
full speed again, U_w = -1), one run per spacing, 1 rank, BoomerAMG.

For each spacing it prints, from the final snapshot (taken in the wall's
frame: u' = u - U_w):
  * gap: the largest |u'| interpolated (bilinear, staggered grid) at the
    midpoints between neighbouring buckle points, over |U_w|: the leak between
    the points the constraint holds at rest;
  * at points: the same bilinear interpolation at the points themselves
    (where the constraint's kernel interpolation is 0): the part of "gap"
    that is the interpolation of a smeared interface, not a gap;
  * flux: the flow through the buckle, the integral of u' dy under the arc at
    its centre over |U_w| H (0 for a solid body);
  * above: u'/|U_w| two cells above the buckle's top, and its change against
    the finest spacing (what the flaps would feel);
  * the constraint solve's GMRES iterations per step and largest slip;
and, for a spacing whose run fails, the error. It asserts nothing.

  /usr/bin/python3 jobs/buckle_spacing.py [--app build/app/retinaflaps] [--spacings 0.5,0.75,1,1.5,2]
      [--dt 1.25e-4] [--keep DIR]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
PERIOD_8DEG = 2.6318945069571624
H = 1.0 / 12


def interp_u(g, x, y):
    """Bilinear interpolation of u (x-faces, y-centres; periodic in x) at (x, y);
    g holds the snapshot's u, x_face and y_centre, read once."""
    u, xf, yc = g["u"], g["x_face"], g["y_centre"]
    nx = u.shape[1]
    dx = xf[1] - xf[0]
    s = ((x - xf[0]) / dx) % nx
    i0 = int(np.floor(s))
    a = s - i0
    j0 = int(np.clip(np.searchsorted(yc, y) - 1, 0, len(yc) - 2))
    b = (y - yc[j0]) / (yc[j0 + 1] - yc[j0])
    i1 = (i0 + 1) % nx
    return ((1 - a) * (1 - b) * u[j0, i0] + a * (1 - b) * u[j0, i1] + (1 - a) * b * u[j0 + 1, i0]
            + a * b * u[j0 + 1, i1])


def measure(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    with h5py.File(os.path.join(d, "fields_000000.h5"), "r") as h:
        uw = float(h.attrs["frame_velocity"])
        X = h["bodies/wall/X"][()]
        f = {"u": h["u"][()], "x_face": h["coordinates/x_face"][()], "y_centre": h["coordinates/y_centre"][()],
             "y_face": h["coordinates/y_face"][()]}
        gap = max(abs(interp_u(f, 0.5 * (X[k, 0] + X[k + 1, 0]), 0.5 * (X[k, 1] + X[k + 1, 1])) - uw)
                  for k in range(len(X) - 1)) / abs(uw)
        # the same interpolation at the points themselves, where the constraint's
        # kernel interpolation is 0: what the bilinear interpolation of the
        # smeared interface gives without any gap
        at = max(abs(interp_u(f, X[k, 0], X[k, 1]) - uw) for k in range(len(X))) / abs(uw)
        top = int(np.argmax(X[:, 1]))
        xc, ytop = X[top, 0], X[top, 1]
        yc, yf = f["y_centre"], f["y_face"]
        col = [interp_u(f, xc, y) - uw for y in yc[yc < ytop]]
        flux = sum(c * (yf[j + 1] - yf[j]) for j, c in enumerate(col)) / (abs(uw) * H)
        dy = yf[1] - yf[0]
        above = (interp_u(f, xc, ytop + 2 * dy) - uw) / abs(uw)
    c = s.get("wall", {}).get("constraint") or s.get("flaps", {}).get("constraint") or {}
    return {"points": len(X), "gap": gap, "at": at, "flux": flux, "above": above, "uw": uw,
            "gmres": c.get("gmres_per_step"), "slip": c.get("slip_max")}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--app", default=os.path.join(ROOT, "build", "app", "retinaflaps"))
    p.add_argument("--spacings", default="0.5,0.75,1,1.5,2")
    p.add_argument("--dt", type=float, default=1.25e-4)
    p.add_argument("--keep", help="keep the runs in this directory")
    p.add_argument("--measure", help="only measure the runs kept in this directory by --keep")
    a = p.parse_args()
    work = a.keep or tempfile.mkdtemp(prefix="rf-buckle-")
    rows, failed = [], []
    try:
        for sp in a.spacings.split(","):
            out = os.path.join(a.measure or work, "spacing_" + sp)
            if a.measure:
                if os.path.exists(os.path.join(out, "fields_000000.h5")):
                    m = measure(out)
                    m["spacing"] = float(sp)
                    rows.append(m)
                else:
                    failed.append((float(sp), "no run kept"))
                continue
            cmd = [a.app, "-case", "stokes_layer", "-wall_treatment", "boundary", "-buckle_height", repr(H),
                   "-grid_lx", "6", "-grid_nx", "360", "-wall_spacing", sp, "-dt", repr(a.dt),
                   "-t_final", repr(PERIOD_8DEG / 2), "-io_field_dt", "0", "-io_initial_fields", "0",
                   "-run_monitor_interval", "0", "-output_dir", out, "-output_overwrite"]
            r = subprocess.run(cmd, cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if r.returncode != 0:  # a spacing the constraint solve cannot take: reported, the others go on
                err = [ln for ln in r.stdout.splitlines() if ln.startswith("retinaflaps: error:")]
                failed.append((float(sp), err[-1] if err else "status %d" % r.returncode))
                print("  spacing %s dx: failed (status %d)" % (sp, r.returncode), flush=True)
                continue
            m = measure(out)
            m["spacing"] = float(sp)
            rows.append(m)
            print("  spacing %s dx: %d points, done" % (sp, m["points"]), flush=True)
    finally:
        if not a.keep and not a.measure:
            shutil.rmtree(work, ignore_errors=True)
    for sp, why in failed:
        print("spacing %g dx: the run failed: %s" % (sp, why))
    if not rows:
        sys.exit("no spacing ran")
    ref = min(rows, key=lambda m: m["spacing"])
    print("\nthe H = L/12 buckle alone, wall as the boundary, alpha = 8 deg, t = T/2 (U_w = %.4f), dt = %g"
          % (ref["uw"], a.dt))
    print("%10s %7s %12s %12s %12s %12s %14s %10s %10s" % ("spacing", "points", "gap |u'|/U", "at points",
                                                     "flux/(U H)",
                                                     "above u'/U", "above - finest", "GMRES/step", "slip max"))
    for m in sorted(rows, key=lambda m: m["spacing"]):
        print("%10.2f %7d %12.2e %12.2e %12.2e %12.5f %14.2e %10.2f %10.2e"
              % (m["spacing"], m["points"], m["gap"], m["at"], m["flux"], m["above"], m["above"] - ref["above"],
                 m["gmres"] or float("nan"), m["slip"] or float("nan")))


if __name__ == "__main__":
    main()
