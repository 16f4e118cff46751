"""1, 2 and 3 ranks give the same flow (issue: MPI tier).

Taylor-Green on the stretched paper-like grid for 40 steps with a tight Poisson
tolerance (rtol 1e-12): the final u, v, p on 1, 2 and 3 ranks must agree to 1e-9
(the Poisson tolerance, amplified by the steps, and nothing else: the operators
are identical, only the order of the AMG's and of the reductions' sums differs).
"""
import glob
import os

import h5py
import numpy as np

import rftest

a = rftest.parse_args()
F = rftest.Failures()
opts = ["-case", "taylor_green", "-grid_lx", "6", "-grid_ly", "2.5", "-grid_nx", "120", "-grid_y_uniform", "1.5",
        "-grid_ny_uniform", "20", "-grid_stretch_ratio", "1.1", "-dt", "0.01", "-max_steps", "40",
        "-pressure_ksp_rtol", "1e-12", "-run_monitor_interval", "0", "-io_initial_fields", "0"]
res = {}
for n in (1, 2, 3):
    _, _, out = rftest.run(a, "ranks%d" % n, opts, ranks=n)
    last = sorted(glob.glob(out + "/fields_*.h5"))[-1]  # the final snapshot, written at the run's end
    with h5py.File(last, "r") as f:
        F.check(int(f.attrs["step"]) == 40, "%d ranks: %s holds step %d (40 expected)"
                % (n, os.path.basename(last), int(f.attrs["step"])))
        res[n] = {k: f[k][()] for k in ("u", "v", "p")}
for n in (2, 3):
    for k in ("u", "v", "p"):
        d = np.abs(res[1][k] - res[n][k]).max()
        F.check(d <= 1e-9, "%s: max |1 rank - %d ranks| = %.3e <= 1e-9 (|%s|_max = %.3f)"
                % (k, n, d, k, np.abs(res[1][k]).max()))
F.exit()
