"""Bad input gives a clear error, a non-zero exit status and no corrupted output.

Input errors (status 1) must name the option or the cause and must not create
the output directory. Runtime failures (status 2: a diverging run, a Poisson
solve that does not converge) must name the cause and the step, and leave a
consistent output directory: summary.json with status "failed: ...", every
row of timeseries.csv complete, every HDF5 snapshot complete (no .tmp file).
"""
import os
import re

import rftest

a = rftest.parse_args()
F = rftest.Failures()
# The Taylor-Green case on its 32 x 16 base grid (the case refines it 4 times by default).
TG = ["-case", "taylor_green", "-run_monitor_interval", "0", "-grid_refine", "1"]
RE = ["-case", "retina", "-dt", "5e-4", "-max_steps", "2", "-run_monitor_interval", "0"]
ST_B = ["-case", "stokes_layer", "-dt", "5e-4", "-grid_lx", "6", "-grid_nx", "360", "-run_monitor_interval", "0"]
ST = ST_B + ["-wall_treatment", "immersed"]  # the immersed wall (the paper's scheme)

# An options file with two values on a line (PETSc alone would abort with its traceback).
os.makedirs(a.workdir, exist_ok=True)
two_values = os.path.join(a.workdir, "two_values.opts")
with open(two_values, "w") as f:
    f.write("-case taylor_green\n-dt 0.1 0.2\n")

input_errors = [
    # (name, options, regex the message must match)
    ("unknown_case", ["-case", "nosuch", "-dt", "0.1"], r"unknown -case 'nosuch'; valid cases: retina, taylor_green, stokes_layer, cantilever, hanging_chain"),
    ("negative_length", TG + ["-dt", "0.1", "-grid_lx", "-1"], r"-grid_lx must be positive"),
    ("zero_height", TG + ["-dt", "0.1", "-grid_ly", "0"], r"-grid_ly must be positive"),
    ("zero_cells", TG + ["-dt", "0.1", "-grid_nx", "0"], r"-grid_nx must be positive"),
    ("ratio_below_1", TG + ["-dt", "0.1", "-grid_stretch_ratio", "0.9"], r"-grid_stretch_ratio must be >= 1"),
    ("too_coarse", TG + ["-dt", "0.1", "-grid_refine", "0.05"], r"-grid_refine 0.05 leaves .* at least 4"),
    ("band_above_top", TG + ["-dt", "0.1", "-grid_y_uniform", "5"], r"-grid_y_uniform must lie in"),
    ("bad_number", TG + ["-dt", "abc"], r"bad value of option -dt: .*abc"),
    ("bad_bool", TG + ["-dt", "0.1", "-io_final_fields", "maybe"], r"bad value of option -io_final_fields"),
    ("no_time_step", TG + ["-run_cfl_target", "0"], r"no time step: give -dt .* or -run_cfl_target"),
    ("negative_dt", TG + ["-dt", "-0.1"], r"-dt must be positive"),
    ("dt_above_diffusion_limit", TG + ["-dt", "0.6"], r"-dt 0.6 exceeds the explicit-diffusion stability limit"),
    ("negative_reynolds", TG + ["-dt", "0.1", "-reynolds", "-5"], r"-reynolds must be positive"),
    ("unused_option", TG + ["-dt", "0.01", "-grid_nxx", "3"], r"options given but not used .*-grid_nxx 3"),
    ("options_for_another_case", TG + ["-dt", "0.01", "-alpha_deg", "12"],
     r"options given but not used by case 'taylor_green' .*-alpha_deg 12"),
    ("two_values_in_options_file", ["-options_file", two_values],
     r"the options file '.*two_values.opts', line 2: '0.2' after -dt 0.1 \(a line holds one option and at most one value\)"),
    ("bad_interval", TG + ["-dt", "0.1", "-io_timeseries_interval", "0"], r"-io_timeseries_interval must be >= 1"),
    ("unknown_ksp", TG + ["-dt", "0.1", "-pressure_ksp_type", "nosuch"], r"KSP type nosuch"),
    ("guess_history_negative", TG + ["-dt", "0.1", "-pressure_guess_history", "-3"],
     r"-pressure_guess_history must be in 0 \.\. 100 \(got -3\)"),
    ("unknown_amg_choice", TG + ["-dt", "0.1", "-pressure_pc_hypre_boomeramg_coarsen_type", "XYZ"],
     r"Unknown option XYZ for -pressure_pc_hypre_boomeramg_coarsen_type"),
    ("missing_options_file", ["-options_file", "/nonexistent/case.opts"],
     r"cannot read the options file '/nonexistent/case.opts'"),
    # the wall and its buckle (case stokes_layer reads them)
    ("negative_buckle", ST + ["-buckle_height", "-0.1"], r"-buckle_height must be >= 0"),
    ("buckle_over_half_circle", ST + ["-buckle_height", "0.5"], r"-buckle_height 0.5 is not below the arc radius"),
    ("buckle_above_band", ST + ["-buckle_height", "0.1666667", "-grid_y_uniform", "0.3", "-grid_ny_uniform", "12"],
     r"reach y = .* above the uniform band of the grid \(-grid_y_uniform 0.3\)"),
    ("buckle_too_long", ["-case", "stokes_layer", "-dt", "5e-4", "-buckle_height", "0.1"],
     r"the buckle \(length .*\) does not fit the domain"),
    ("zero_amplitude", ST + ["-alpha_deg", "0"], r"-alpha_deg must be positive"),
    ("negative_amplitude", ST + ["-alpha_deg", "-8"], r"-alpha_deg must be positive"),
    ("negative_duration", ST + ["-saccade_duration", "-0.01"], r"-saccade_duration must be positive"),
    ("zero_duration_law", ST + ["-saccade_law_intercept", "0", "-saccade_law_slope", "0"],
     r"the saccade duration must be positive"),
    ("unknown_kernel", ST + ["-ib_kernel", "gauss"], r"unknown kernel 'gauss' for -ib_kernel; valid kernels: peskin4, roma3"),
    ("wall_too_low", ST + ["-wall_y", "0.04"], r"-wall_y 0.04 is too low"),
    ("unknown_wall_treatment", ST + ["-wall_treatment", "lab"], r"-wall_treatment 'lab' is not known"),
    ("wall_y_with_boundary", ST_B + ["-wall_y", "0.1"],
     r"-wall_y is not used with -wall_treatment boundary: the flat wall is then the bottom of the domain"),
    ("negative_point_min_height", ST + ["-wall_point_min_height", "-1"], r"-wall_point_min_height must be >= 0"),
    ("light_flap", ST + ["-flap_density", "900"], r"-flap_density \(900\.?\) must exceed -fluid_density"),
    ("flap_below_wall", RE + ["-buckle_height", "0.08333333333333333", "-flap_angle_deg", "2"],
     r"the left flap would start inside the buckle \(its point \d+ at .* lies below the wall surface"),
    ("uncoupled_flaps_with_boundary", RE + ["-flap_coupling", "false"], r"-flap_coupling false needs -wall_treatment immersed"),
    ("constraint_tol", RE + ["-constraint_tol", "0"], r"-constraint_tol must lie in \(0, 1\)"),
    # flaps and run length
    ("flap_in_buckle", RE + ["-buckle_height", "0.1666667", "-flap_angle_deg", "5"],
     r"the left flap would start inside the buckle"),
    ("zero_gap", RE + ["-flap_tip_gap", "0"], r"-flap_tip_gap must be positive"),
    ("negative_gap", RE + ["-flap_tip_gap", "-0.2"], r"-flap_tip_gap must be positive"),
    ("few_points", RE + ["-flap_points", "5"], r"-flap_points must be >= 10"),
    ("bad_angle", RE + ["-flap_angle_deg", "95"], r"-flap_angle_deg must lie in \(0, 90\)"),
    ("positive_gain", RE + ["-coupling_beta2", "100"], r"the feedback gains must be negative"),
    ("gravity_one_number", ["-case", "cantilever", "-dt", "0.01", "-gravity", "1"], r"-gravity needs two numbers"),
    ("structure_without_dt", ["-case", "cantilever", "-run_cfl_target", "0.5"], r"case 'cantilever' has no flow: give a fixed -dt"),
    ("periodic_without_dt", ["-case", "retina", "-run_cfl_target", "0.2"], r"follows the wall's period: give a fixed -dt"),
    ("periods_without_wall", TG + ["-dt", "0.1", "-periods", "2"], r"-periods needs a case with a wall motion"),
    ("periods_and_t_final", RE + ["-periods", "2", "-t_final", "3"], r"give -t_final or -periods, not both"),
    # the grid is split in y among the ranks: 4 rows cannot go to 5 ranks
    ("rows_fewer_than_ranks", TG + ["-dt", "0.1", "-grid_refine", "0.25"],
     r"the grid has 4 rows, fewer than the 5 MPI ranks it is split over"),
]
# Every input error on 1 rank; a selection also on 2 ranks (the checks are
# identical on every rank: one error line, no hang).
on_two_ranks = {"unknown_case", "bad_number", "unused_option", "two_values_in_options_file", "unknown_amg_choice", "missing_options_file",
                "buckle_above_band", "unknown_kernel"}
for name, opts, pattern in input_errors:
    for ranks in ((1, 2) if name in on_two_ranks else (5,) if name == "rows_fewer_than_ranks" else (1,)):
        status, out, outdir = rftest.run(a, name, opts, ranks=ranks, expect_ok=False)
        msg = [ln for ln in out.splitlines() if ln.startswith("retinaflaps: error:")]
        F.check(status == 1, "%s (%d rank%s): exit status %d == 1" % (name, ranks, "s" if ranks > 1 else "", status))
        F.check(len(msg) == 1 and re.search(pattern, msg[0]) is not None,
                "%s: one error line matching /%s/: %s" % (name, pattern, msg))
        F.check(not os.path.exists(outdir), "%s: no output directory created" % name)


def check_consistent_output(name, outdir):
    s = rftest.summary(outdir)
    F.check(s["status"].startswith("failed: "), "%s: summary.json records the failure: %s" % (name, s["status"]))
    header, rows = rftest.read_csv(os.path.join(outdir, "timeseries.csv"))
    F.check(all(len(r) == len(header) for r in rows), "%s: every timeseries row complete (%d rows)" % (name, len(rows)))
    F.check(not any(f.endswith(".tmp") for f in os.listdir(outdir)), "%s: no temporary files left" % name)
    import h5py
    for f in os.listdir(outdir):
        if f.endswith(".h5"):
            with h5py.File(os.path.join(outdir, f), "r") as h:
                F.check("time" in h.attrs and ("u" in h or "bodies" in h), "%s: snapshot %s complete" % (name, f))


runtime_errors = [
    ("cfl_guard", TG + ["-dt", "0.45", "-max_steps", "5"],
     r"flow is diverging at step 1 .*CFL number .* exceeds -run_cfl_max 1"),
    ("poisson_not_converged", TG + ["-dt", "0.1", "-pressure_ksp_max_it", "1", "-pressure_ksp_rtol", "1e-14"],
     r"pressure Poisson solve of step 1 did not converge: DIVERGED_ITS"),
    ("nan", TG + ["-reynolds", "1e8", "-dt", "3", "-run_cfl_max", "1e300", "-max_steps", "100", "-t_final", "0"],
     r"flow diverged at step \d+: the pressure Poisson problem is not finite"),
    ("flaps_diverge", ["-case", "hanging_chain", "-dt", "0.05", "-run_monitor_interval", "0"],
     r"the flaps diverged: the inextensibility projection did not converge"),
    ("constraint_not_converged", RE + ["-grid_refine", "0.5", "-constraint_newton_max", "1", "-constraint_tol", "1e-9",
                                       "-constraint_startup_levels", "0"],
     r"step 1: the constraint solve did not converge at t = .*largest slip .* exceeds -constraint_tol 1e-09.*"
     r"the step already halved 3 times"),
]
for name, opts, pattern in runtime_errors:
    for ranks in (1, 2):
        status, out, outdir = rftest.run(a, name, opts, ranks=ranks, expect_ok=False)
        msg = [ln for ln in out.splitlines() if ln.startswith("retinaflaps: error:")]
        F.check(status == 2, "%s (%d ranks): exit status %d == 2" % (name, ranks, status))
        F.check(len(msg) == 1 and re.search(pattern, msg[0]) is not None,
                "%s: one error line matching /%s/: %s" % (name, pattern, msg))
        check_consistent_output(name, outdir)
# -run_strict_options false: an unused option is a warning, and the run goes on.
status, out, outdir = rftest.run(a, "unused_allowed", TG + ["-dt", "0.01", "-max_steps", "2", "-grid_nxx", "3",
                                                         "-run_strict_options", "false"], expect_ok=False)
F.check(status == 0 and "WARNING: options given but not used by case 'taylor_green'" in out and "-grid_nxx 3" in out,
        "-run_strict_options false: an unused option warns and the run completes (status %d)" % status)
# A buckle above L/6 runs, with a warning.
status, out, outdir = rftest.run(a, "tall_buckle", ST + ["-buckle_height", "0.2", "-max_steps", "2"], expect_ok=False)
F.check(status == 0 and "WARNING: -buckle_height 0.2 exceeds L/6" in out, "H = 0.2 runs and warns (status %d)" % status)
F.exit()
