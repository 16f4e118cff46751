"""Stokes' second problem with the wall as the domain's boundary (VALIDATION.md section 3, MODEL.md section 10).

-wall_treatment boundary: the flow is solved in the frame translating with the
wall, whose flat part is the grid's no-slip bottom y' = 0; the fluid is at rest
in the lab frame at t = 0 (u' = -1) and feels the frame's body force
-dU_w/dt. alpha = 8 deg (Re = 128, T = 2.632, k = 12.36). Amplitude and phase
of the lab-frame u = u' + U_w at y' = 0.5/k, 1/k, 2/k over the last period are
compared with the exact exp(-k y') cos(omega t - k y').

Runs: dy = 1/40 (the paper's grid), 1/80 and 1/160, 8 periods each (after 4
the start's transient still adds 5e-4 to the errors at 2/k on dy = 1/160, a
third of them; after 8 about 4e-5), dt = 2.5e-4 (adjusted to T / 10528;
halving it changes no error by more than 1e-5 on dy = 1/160), on a strip 4
cells wide (-grid_nx 4 x the refinement; the flow is one-dimensional, the
case's 6 cells give the same errors to 1e-15 at twice the cost).

Checks:
  * on the paper's grid every amplitude error within 2 % and every phase error
    within 0.02 rad;
  * every error falls at least 3x per halving of dy;
  * every error within 2e-4 of the semi-discrete 1-D model of the same scheme
    (the no-slip ghost row u_{-1} = 2 U_w - u_0, the same cubic sampling,
    exact in time), which the 2-D code must reproduce: a wrong ghost row or a
    missing frame force would not;
  * the output is in the lab frame: a probe on the wall reads U_w(t) at every
    step; in a snapshot at t = T/8 (X_p = A sin(pi/4), U_w = cos(pi/4)) the
    x coordinates are shifted by X_p, the fluid far from the wall is at rest,
    and /u, the centred velocity and a probe on a u row agree.
"""
import cmath
import math
import os

import h5py
import numpy as np

import rftest

a = rftest.parse_args()
F = rftest.Failures()
BASE = ["-case", "stokes_layer", "-alpha_deg", "8", "-wall_treatment", "boundary", "-dt", "2.5e-4", "-grid_nx", "4",
        "-run_monitor_interval", "0", "-io_timeseries_interval", "200", "-io_initial_fields", "0",
        "-io_final_fields", "0"]
HEIGHTS = (0.5, 1, 2)


def thomas(lower, diag, upper, rhs):
    """Solves a tridiagonal system (complex)."""
    n = len(diag)
    c, d = [0j] * n, [0j] * n
    c[0], d[0] = upper[0] / diag[0], rhs[0] / diag[0]
    for j in range(1, n):
        m = diag[j] - lower[j] * c[j - 1]
        c[j] = upper[j] / m if j < n - 1 else 0
        d[j] = (rhs[j] - lower[j] * d[j - 1]) / m
    x = [0j] * n
    x[-1] = d[-1]
    for j in range(n - 2, -1, -1):
        x[j] = d[j] - c[j] * x[j + 1]
    return x


def model(omega, k, r):
    """Errors of the semi-discrete scheme on dy = 1/(40 r): the periodic state
    i omega u_j = nu (u_{j+1} - 2 u_j + u_{j-1}) / dy^2 in the lab frame, wall
    u = 1 through the ghost row u_{-1} = 2 - u_0, free slip at y = 1.5, sampled
    as the case samples (cubic on the four nearest rows)."""
    nu = omega / (2 * k * k)
    dy = 1.0 / (40 * r)
    n = int(round(1.5 / dy))
    s = nu / dy ** 2
    diag = [1j * omega + 2 * s] * n
    diag[0] += s       # u_{-1} = 2 - u_0
    diag[-1] -= s      # u_n = u_{n-1}
    lower, upper = [-s] * n, [-s] * n
    rhs = [0j] * n
    rhs[0] = 2 * s
    u = thomas(lower, diag, upper, rhs)
    yc = [(j + 0.5) * dy for j in range(n)]
    amp, ph = [], []
    for h in HEIGHTS:
        y = h / k
        j0 = max(0, int(math.floor(y / dy - 0.5)) - 1)
        val = 0j
        for q in range(4):
            w = 1.0
            for p in range(4):
                if p != q:
                    w *= (y - yc[j0 + p]) / (yc[j0 + q] - yc[j0 + p])
            val += w * u[j0 + q]
        # Re(val e^{i omega t}) = |val| cos(omega t + arg val) against exp(-k y) cos(omega t - k y)
        amp.append(abs(val) / math.exp(-k * y) - 1)
        d = -cmath.phase(val) - k * y
        ph.append(d - 2 * math.pi * math.floor(d / (2 * math.pi) + 0.5))
    return amp, ph


res = {}
for r in (1, 2, 4):
    _, _, out = rftest.run(a, "boundary_r%d" % r, BASE + ["-grid_refine", str(r), "-periods", "8"])
    s = rftest.summary(out)
    st = s["stokes_layer"]
    F.check(st["analysed_period_complete"], "dy=1/%d: a full last period analysed" % (40 * r))
    F.check(s["wall"]["treatment"] == "boundary" and s["wall"]["points"] == 0 and s["wall"]["y_wall"] == 0,
            "dy=1/%d: the flat wall is the bottom alone (treatment %s, %d points, y_wall %g)"
            % (40 * r, s["wall"]["treatment"], s["wall"]["points"], s["wall"]["y_wall"]))
    omega, k = s["parameters"]["omega"], s["parameters"]["k"]
    ma, mp = model(omega, k, r)
    amp, ph = st["amplitude_rel_error"], st["phase_error"]
    res[r] = (amp, ph)
    print("dy = 1/%d: amplitude errors %s (model %s), phase errors %s (model %s)"
          % (40 * r, ", ".join("%+.5f" % x for x in amp), ", ".join("%+.5f" % x for x in ma),
             ", ".join("%+.5f" % x for x in ph), ", ".join("%+.5f" % x for x in mp)))
    for h, ea, ep, xa, xp in zip(HEIGHTS, amp, ph, ma, mp):
        if r == 1:
            F.check(abs(ea) <= 0.02, "dy=1/40 y'=%g/k: amplitude error %+.4f within 2 %%" % (h, ea))
            F.check(abs(ep) <= 0.02, "dy=1/40 y'=%g/k: phase error %+.4f within 0.02 rad" % (h, ep))
        F.check(abs(ea - xa) <= 2e-4 and abs(ep - xp) <= 2e-4,
                "dy=1/%d y'=%g/k: errors %+.5f, %+.5f within 2e-4 of the semi-discrete model's %+.5f, %+.5f"
                % (40 * r, h, ea, ep, xa, xp))
for r in (1, 2):
    for m, h in enumerate(HEIGHTS):
        ra = res[r][0][m] / res[2 * r][0][m]
        rp = res[r][1][m] / res[2 * r][1][m]
        F.check(ra >= 3 and rp >= 3, "dy=1/%d -> 1/%d, y'=%g/k: error ratios %.2f (amplitude), %.2f (phase) >= 3"
                % (40 * r, 80 * r, h, ra, rp))

# Output in the lab frame: a snapshot at t = T/8, probes on the wall and on the
# third u row (probes.csv holds 12 digits: the wall probe is checked to 1e-10).
dy = 1.0 / 40
probes = [(0.0123, 0.0), (0.0571, 2.5 * dy)]
_, _, out = rftest.run(a, "boundary_frame", BASE + ["-grid_refine", "1", "-t_final", "0.3289868133696453",
                                                    "-io_final_fields", "1", "-io_timeseries_interval", "1",
                                                    "-probes", ",".join("%g,%g" % p for p in probes)])
s = rftest.summary(out)
T, A = s["parameters"]["derived"]["period_T"], s["parameters"]["derived"]["amplitude_A_over_L"]
header, rows = rftest.read_csv(os.path.join(out, "probes.csv"))
wall_err = max(abs(row[1] - math.cos(2 * math.pi * row[0] / T)) for row in rows)
F.check(wall_err < 1e-10, "probe on the wall: u = U_w(t) at every step (max |u - U_w| %.1e)" % wall_err)
snaps = sorted(f for f in os.listdir(out) if f.startswith("fields_") and f.endswith(".h5"))
with h5py.File(os.path.join(out, snaps[-1]), "r") as h:
    t = float(h.attrs["time"])
    xp, uw = A * math.sin(2 * math.pi * t / T), math.cos(2 * math.pi * t / T)
    shift, speed = float(h.attrs["frame_shift"]), float(h.attrs["frame_velocity"])
    F.check(abs(t - T / 8) < 1e-9 and abs(shift - xp) < 1e-12 and abs(speed - uw) < 1e-12,
            "snapshot at t = %.6f (T/8): frame_shift %.6f = X_p, frame_velocity %.6f = U_w" % (t, shift, speed))
    xf = h["coordinates/x_face"][()]
    dx = 0.1 / 4
    F.check(np.max(np.abs(xf - (np.arange(len(xf)) * dx + xp))) < 1e-12, "x faces in the lab frame: i dx + X_p")
    u, vel = h["u"][()], h["velocity"][()]
    far = np.max(np.abs(u[-5:, :]))
    F.check(far < 1e-6, "the fluid far from the wall is at rest in the lab frame (max |u| %.1e in the top rows)" % far)
    last = rows[-1]
    agree = max(np.max(np.abs(u[2, :] - last[3])), np.max(np.abs(vel[2, :, 0] - last[3])))
    F.check(abs(last[0] - t) < 1e-12 and agree < 1e-12,
            "probe on the third u row, /u and the centred velocity agree (lab u %.6f, max difference %.1e)"
            % (last[3], agree))
F.exit()
