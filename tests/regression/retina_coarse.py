"""Regression: a short retina run on a coarse grid against stored numbers.

H = 1/12, alpha = 8 deg, grid refined by 0.75 (270 x 57 cells), 120 points per
flap, 200 steps of dt = 5e-4 (t = 0.1), Poisson rtol 1e-10, 2 ranks. The stored
values (regression/retina_coarse.json) come from the same command; they are
compared with a tolerance of 1e-7 absolute on positions and heights, 1e-6
relative on the kinetic energy (the pressure solve's tolerance and the order of
parallel sums allow differences well below that). Regenerate with --update
after a deliberate change of the numerics, and say why in the commit.

--variant subiterated: the same run with the sub-iterated coupling
(rftest.COUPLING_SUBITERATED), against its own stored
numbers (regression/retina_coarse_subiterated.json); it also checks that the
sub-iterations do what they are for on this run: over steps 100-200 the median
of the flaps' largest slip is below 0.8 times that of the same gains in one
pass (measured 2026-12-15: 0.0092 against 0.0143, ratio 0.64), and the passes
end on the tolerance, not on the limit, at 90 % of the steps or more (measured
95.5 %).

--variant multiplier: the same passes with the Uzawa update of the multiplier
(rftest.COUPLING_MULTIPLIER, -coupling_multiplier 0.35), against its own
stored numbers (regression/retina_coarse_multiplier.json); over steps 100-200
the median of the flaps' largest slip is below 0.8 times, and its largest value
below 0.9 times, those of the sub-iterated run without the update (measured
2026-12-16: median 0.0063 against 0.0092, ratio 0.68; largest 0.0106 against
0.0139, ratio 0.76). On this grid and dt the passes end on their limit at most
steps (94 %), so the test does not ask them to end on the tolerance.

--variant joint: the same passes with the wall's and the flaps' points forced
together (rftest.COUPLING_JOINT, -coupling_joint_forcing, regularisation 1),
against its own stored numbers (regression/retina_coarse_joint.json), with the
same limits as the multiplier against the sub-iterated run without it
(measured 2026-12-16: median 0.0056 against 0.0092, ratio 0.61; largest 0.0107
against 0.0139, ratio 0.77).

--variant joint_projected: the joint forcing with the flaps' slip of the
projected velocity corrected (rftest.COUPLING_JOINT_PROJECTED,
-coupling_projection_passes 5), against its own stored numbers
(regression/retina_coarse_joint_projected.json); over steps 100-200 the median
of the flaps' largest slip below 0.9 times, and its largest value below 0.8
times, those of the joint forcing without the corrections (measured
2026-12-17: median 0.0045 against 0.0056, ratio 0.80; largest 0.0070 against
0.0107, ratio 0.65). Also: the corrections ran (176 of the 200 steps on this
grid), and the velocity stays divergence free after them (max |D u| at most
1e-8 at every step; measured 3.8e-10, as without them).

--variant joint_krylov: the same corrections as GMRES iterations
(rftest.COUPLING_JOINT_KRYLOV, -coupling_projection_krylov), against its own
stored numbers (regression/retina_coarse_joint_krylov.json); over steps 100-200
the median of the flaps' largest slip below 0.9 times, and its largest value
below 0.8 times, those of the repeated corrections (measured 2026-12-17:
median 0.0038 against 0.0045, ratio 0.84; largest 0.0050 against 0.0070, ratio
0.71). Also: the corrections ran (142 steps), max |D u| at most 1e-8 (3.3e-9),
and the residual of the corrected velocity equals the one GMRES computed for
it (summary's projection_krylov_residual_error_max at most 1e-8; measured
7.0e-11), which checks the linearity of the operator and the bookkeeping of
the increments (the Arnoldi relation A Z = V H holds by construction, whatever
the coefficients H). That the basis V is orthonormal in GMRES's inner product
is checked on its own: the norm of the residual vector against the
least-squares residual |c|_2 (projection_krylov_orthogonality_error_max at
most 1e-10, relative to |r0|; measured 8e-15; with the Gram-Schmidt
coefficients taken in the unweighted product while the weighted one is set,
a deliberate fault, 0.52 in the weighted run below, whose residual check
still passed).

--variant joint_krylov_new: those GMRES corrections at the flaps' points after
the step, X^{n+1} (rftest.COUPLING_JOINT_KRYLOV_NEW,
-coupling_projection_new_positions), against its own stored numbers
(regression/retina_coarse_joint_krylov_new.json); over steps 100-200 the
median of the flaps' largest slip below 0.9 times, and its largest value below
0.8 times, those of the corrections at X^n (measured 2026-12-17: median 0.0029
against 0.0038, ratio 0.77; largest 0.0038 against 0.0050, ratio 0.77); the
corrections ran, max |D u| at most 1e-8, and the residual check as above. Also
the same run with the weighted inner product (-coupling_projection_krylov_weighting
1): its residual and orthogonality checks (at most 1e-8 and 1e-10; measured
3.8e-11 and 5e-15) and its median slip
below 0.9 times that of the corrections at X^n (measured 0.0030, ratio 0.79).
And the bound on the increments (-coupling_projection_krylov_max_growth 2):
the unbounded run's increments exceed it (measured up to 81 times the joint
forcing's solve of r0), the bounded run's applied increments stay within it
(measured 1.75), the bound ended iterations (196), and its residual check
holds (at most 1e-8; measured 3.8e-12). With the bound holding only below a
flaps' residual S (-coupling_projection_krylov_bound_slip): S = 1, above every
residual, repeats the bounded run's growth and iteration count exactly; S =
1e-12, below all, the unbounded run's. And the kinetic energy the
corrections add: GMRES's prediction of it against the corrected velocity's
(at most 1e-8 of the flow's energy; measured 1.3e-14; without the prediction's
cross term, a deliberate fault, 4.6e-2), and the bound on it
(-coupling_projection_krylov_max_energy at a tenth of the unbounded run's
largest, measured 9.0e-2): the energy added stays within it (measured
4.4e-4), it ended iterations (2), and the checks hold (9.5e-15, 1.5e-11).

--variant joint_direct: the joint forcing with the flaps' penalty forcing solved
exactly (rftest.COUPLING_JOINT_DIRECT, -coupling_penalty_direct) instead of by
30 Richardson iterations, against its own stored numbers
(regression/retina_coarse_joint_direct.json), with the same limits (measured
2026-12-17: median 0.0056 against 0.0092, ratio 0.61; largest 0.0104 against
0.0139, ratio 0.75).

The default variant also writes snapshots every 50 steps and checks that a
snapshot's flaps hold the fluid's velocity of their own time: the largest
|fluid_velocity - velocity| over a snapshot's points equals the flap_slip that
timeseries.csv reports for the next step (measured at its start, from the same
u and X) to 1e-12.
"""
import json
import os
import statistics
import sys

import h5py
import numpy as np

import rftest

# Each variant: its coupling options and, for the coupled variants, the run it
# is compared with (its name and coupling, how the message calls it) and the
# limits on the ratios of the flaps' largest slip over steps 100-200.
STATS = {"median": statistics.median, "largest": max}
VARIANTS = {
    "default": ([], None),
    "subiterated": (rftest.COUPLING_SUBITERATED,
                    ("retina_one_pass", rftest.COUPLING_ONE_PASS, "in one pass", {"median": 0.8})),
    "multiplier": (rftest.COUPLING_MULTIPLIER,
                   ("retina_subiterated", rftest.COUPLING_SUBITERATED, "without the multiplier update",
                    {"median": 0.8, "largest": 0.9})),
    "joint": (rftest.COUPLING_JOINT,
              ("retina_subiterated", rftest.COUPLING_SUBITERATED, "without the joint forcing",
               {"median": 0.8, "largest": 0.9})),
    "joint_direct": (rftest.COUPLING_JOINT_DIRECT,
                     ("retina_subiterated", rftest.COUPLING_SUBITERATED, "without the joint forcing",
                      {"median": 0.8, "largest": 0.9})),
    "joint_projected": (rftest.COUPLING_JOINT_PROJECTED,
                        ("retina_joint", rftest.COUPLING_JOINT, "without the corrections",
                         {"median": 0.9, "largest": 0.8})),
    "joint_krylov": (rftest.COUPLING_JOINT_KRYLOV,
                     ("retina_joint_projected", rftest.COUPLING_JOINT_PROJECTED, "with the repeated corrections",
                      {"median": 0.9, "largest": 0.8})),
    "joint_krylov_new": (rftest.COUPLING_JOINT_KRYLOV_NEW,
                         ("retina_joint_krylov", rftest.COUPLING_JOINT_KRYLOV, "at the step's points",
                          {"median": 0.9, "largest": 0.8})),
}


def extra(p):
    p.add_argument("--update", action="store_true")
    p.add_argument("--variant", choices=sorted(VARIANTS), default="default")


a = rftest.parse_args(extra)
F = rftest.Failures()
suffix = "" if a.variant == "default" else "_" + a.variant
ref_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "retina_coarse%s.json" % suffix)
opts = rftest.RETINA_COARSE + ["-max_steps", "200", "-pressure_ksp_rtol", "1e-10", "-io_initial_fields", "0",
                               "-io_final_fields", "0"]
coupling, reference = VARIANTS[a.variant]
snapshots = ["-io_field_interval", "50"] if a.variant == "default" else []
_, _, out = rftest.run(a, "retina" + suffix, opts + coupling + snapshots, ranks=2)
s = rftest.summary(out)
header, rows = rftest.read_csv(out + "/timeseries.csv")
last = dict(zip(header, rows[-1]))
got = {k: last[k] for k in ("t", "tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right",
                            "kinetic_energy")}
if a.update:
    with open(ref_path, "w") as f:
        json.dump(got, f, indent=1, sort_keys=True)
    print("stored", got)
    sys.exit(0)
with open(ref_path) as f:
    ref = json.load(f)
for k, v in ref.items():
    if k == "kinetic_energy":
        F.check(abs(got[k] / v - 1) <= 1e-6, "%s: %.12g vs stored %.12g (relative 1e-6)" % (k, got[k], v))
    else:
        F.check(abs(got[k] - v) <= 1e-7, "%s: %.12g vs stored %.12g (absolute 1e-7)" % (k, got[k], v))
if reference:
    name, coupling1, label, limits = reference
    _, _, out1 = rftest.run(a, name, opts + coupling1, ranks=2)
    h1, r1 = rftest.read_csv(out1 + "/timeseries.csv")
    i, i1 = header.index("flap_slip"), h1.index("flap_slip")
    for stat, limit in sorted(limits.items()):
        m, m1 = STATS[stat](r[i] for r in rows[100:]), STATS[stat](r[i1] for r in r1[100:])
        F.check(m < limit * m1, "%s flap slip, steps 100-200: %.4f %s < %.2f x %.4f %s"
                % (stat, m, a.variant, limit, m1, label))
if snapshots:
    slip_of_step = {int(r[header.index("step")]): r[header.index("flap_slip")] for r in rows}
    k = compared = 0
    while os.path.exists(os.path.join(out, "fields_%06d.h5" % k)):
        with h5py.File(os.path.join(out, "fields_%06d.h5" % k), "r") as f:
            n = int(f.attrs["step"])
            d = max(np.hypot(*(f["bodies/flap_%s/fluid_velocity" % side][()] - f["bodies/flap_%s/velocity" % side][()]).T).max()
                    for side in ("left", "right"))
        if n + 1 in slip_of_step:
            F.check(abs(d - slip_of_step[n + 1]) <= 1e-12, "snapshot %d (step %d): largest |fluid_velocity - velocity| "
                    "%.10f = flap_slip of step %d %.10f" % (k, n, d, n + 1, slip_of_step[n + 1]))
            compared += 1
        k += 1
    F.check(k >= 4 and compared >= 3, "%d snapshots written (4 expected: steps 50, 100, 150, 200), %d compared with "
            "the next step's row (3 expected)" % (k, compared))
if a.variant == "subiterated":
    k, c = header.index("coupling_subiterations"), header.index("coupling_subiteration_change")
    done = sum(1 for r in rows[1:] if r[c] < 1e-3) / float(len(rows) - 1)
    F.check(done >= 0.9, "the passes end on -coupling_subiteration_tol at %.1f %% of the steps (>= 90 %%; mean %.2f repeated passes)"
            % (100 * done, sum(r[k] for r in rows[1:]) / float(len(rows) - 1)))
if a.variant in ("joint_projected", "joint_krylov", "joint_krylov_new"):
    steps = s["flaps"]["projection_corrected_steps"]
    F.check(steps > 0, "the projected velocity was corrected at %d of the %d steps" % (steps, len(rows) - 1))
    d = max(r[header.index("max_div")] for r in rows)
    F.check(d <= 1e-8, "max |D u| over the steps %.2e <= 1e-8 with the corrections" % d)
if a.variant in ("joint_krylov", "joint_krylov_new"):
    e = s["flaps"]["projection_krylov_residual_error_max"]
    F.check(e <= 1e-8, "residual after the GMRES corrections against GMRES's own: largest difference %.2e <= 1e-8" % e)
    e = s["flaps"]["projection_krylov_orthogonality_error_max"]
    F.check(e <= 1e-10, "GMRES's basis orthonormal: | |r|_D - |c|_2 | / |r0|_D at most %.2e <= 1e-10" % e)
if a.variant == "joint_krylov_new":
    # The weighted inner product: the Arnoldi process in it, and what it gives.
    _, _, outw = rftest.run(a, "retina_joint_krylov_weighted",
                            opts + coupling + ["-coupling_projection_krylov_weighting", "1"], ranks=2)
    sw = rftest.summary(outw)
    e = sw["flaps"]["projection_krylov_residual_error_max"]
    F.check(e <= 1e-8, "weighted GMRES: residual of the corrected velocity against GMRES's own %.2e <= 1e-8" % e)
    e = sw["flaps"]["projection_krylov_orthogonality_error_max"]
    F.check(e <= 1e-10, "weighted GMRES: basis orthonormal in the weighted inner product: | |r|_D - |c|_2 | / |r0|_D "
            "at most %.2e <= 1e-10" % e)
    hw, rw = rftest.read_csv(outw + "/timeseries.csv")
    m = statistics.median(r[hw.index("flap_slip")] for r in rw[100:])
    m1 = statistics.median(r[h1.index("flap_slip")] for r in r1[100:])
    F.check(m < 0.9 * m1, "weighted GMRES: median flap slip, steps 100-200: %.4f < 0.90 x %.4f at the step's points"
            % (m, m1))
    # The bound on the increments: honoured, and acting (the unbounded run's
    # increments exceed it).
    G = 2.0
    g0 = s["flaps"]["projection_krylov_growth_max"]
    F.check(g0 > G, "unbounded GMRES: increments up to %.2f times M^-1 r0's (> %g, so the bound below acts)" % (g0, G))
    _, _, outb = rftest.run(a, "retina_joint_krylov_bounded",
                            opts + coupling + ["-coupling_projection_krylov_max_growth", str(G)], ranks=2)
    sb = rftest.summary(outb)["flaps"]
    F.check(sb["projection_krylov_growth_max"] <= G,
            "bounded GMRES: increments applied at most %.4f <= %g times M^-1 r0's" % (sb["projection_krylov_growth_max"], G))
    F.check(sb["projection_krylov_growth_stops"] > 0,
            "bounded GMRES: %d iterations ended by the bound (> 0)" % sb["projection_krylov_growth_stops"])
    F.check(sb["projection_krylov_residual_error_max"] <= 1e-8,
            "bounded GMRES: residual of the corrected velocity against GMRES's own %.2e <= 1e-8"
            % sb["projection_krylov_residual_error_max"])
    # -coupling_projection_krylov_bound_slip S: the bound holds only below the
    # residual S. Above every residual of the run it always holds (the bounded
    # run again); below all of them never (the unbounded run again).
    for S, ref, label in (("1", sb, "bounded"), ("1e-12", s["flaps"], "unbounded")):
        _, _, outs = rftest.run(a, "retina_joint_krylov_bound_slip_" + S,
                                opts + coupling + ["-coupling_projection_krylov_max_growth", str(G),
                                                   "-coupling_projection_krylov_bound_slip", S], ranks=2)
        ss = rftest.summary(outs)["flaps"]
        F.check(ss["projection_krylov_growth_max"] == ref["projection_krylov_growth_max"] and
                ss["projection_corrections"] == ref["projection_corrections"],
                "bound below a residual of %s: growth applied %.6g and %d GMRES iterations, as the %s run's "
                "(%.6g, %d)" % (S, ss["projection_krylov_growth_max"], ss["projection_corrections"], label,
                                ref["projection_krylov_growth_max"], ref["projection_corrections"]))
if a.variant == "joint_krylov_new":
    # The kinetic energy the corrections add: GMRES's prediction of it from
    # the directions' fields against the corrected velocity's, and its bound
    # honoured and acting (set at a tenth of the unbounded run's largest).
    e = s["flaps"]["projection_krylov_energy_error_max"]
    F.check(e <= 1e-8, "energy added by the GMRES corrections against its prediction: largest difference %.2e <= 1e-8 "
            "of the flow's" % e)
    e0 = s["flaps"]["projection_krylov_energy_added_max"]
    F.check(e0 > 0, "unbounded GMRES: the corrections add up to %.3e of the flow's kinetic energy in a step (> 0)" % e0)
    E = 0.1 * e0
    _, _, oute = rftest.run(a, "retina_joint_krylov_energy",
                            opts + coupling + ["-coupling_projection_krylov_max_energy", "%.6e" % E], ranks=2)
    se = rftest.summary(oute)["flaps"]
    F.check(se["projection_krylov_energy_added_max"] <= E * (1 + 1e-12),
            "energy-bounded GMRES: energy added at most %.4e <= %.4e of the flow's"
            % (se["projection_krylov_energy_added_max"], E))
    F.check(se["projection_krylov_energy_stops"] > 0,
            "energy-bounded GMRES: %d iterations ended by the bound (> 0)" % se["projection_krylov_energy_stops"])
    F.check(se["projection_krylov_energy_error_max"] <= 1e-8 and se["projection_krylov_residual_error_max"] <= 1e-8,
            "energy-bounded GMRES: energy and residual checks %.2e, %.2e <= 1e-8"
            % (se["projection_krylov_energy_error_max"], se["projection_krylov_residual_error_max"]))
F.check(s["flaps"]["tip_spring_max_excess"] < 0.01, "tip spring excess %.2e < 1 %%" % s["flaps"]["tip_spring_max_excess"])
F.exit()
