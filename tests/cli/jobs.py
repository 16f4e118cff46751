"""The job scripts: every script in jobs/ parses (bash -n), the sweep's dry run
prints the array submission for the 15 cases, every case file it names exists
and sets the case's alpha and H, and the convergence runner's case files exist.

Options with commas, spaces and quotes given to jobs/submit_sweep.sh arrive
intact: in its dry run, and through jobs/sweep_slurm.sbatch run as SLURM would
run an array task (SLURM_ARRAY_TASK_ID set, the options file the submission
writes; the application replaced by a stub that records its arguments).

jobs/run_case.sh and the smoke-test trap: a 5-step run (-max_steps 5) into a
directory is recorded with its settings; run again with the same settings it is
skipped, saying what ended it (max_steps); run with the study's settings (no
-max_steps) into the same directory it is refused (status 1), naming the
difference, and the directory is left as it was.

jobs/dt_study.py's table (--table-only) on synthetic periods.csv files of
one case: hhat = 0.2 + 0.01 (dt / dt0)^2 (periods alternating by +-0.001 about
it), at dt0 x {1, 1/2, 1/4}:
the Richardson limit 0.2 and order 2 found, each run's change against it
(+5 %, +1.25 %, +0.31 %), and the noise floor from dt0 x {0.99, 1, 1.01}
(their spread, 0.19 %)."""
import glob
import os
import re
import subprocess

import rftest

a = rftest.parse_args()
F = rftest.Failures()
for path in sorted(glob.glob("jobs/*.sh") + glob.glob("jobs/*.sbatch")):
    p = subprocess.run(["bash", "-n", path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    F.check(p.returncode == 0, "bash -n %s %s" % (path, p.stdout.strip()))
p = subprocess.run(["jobs/submit_sweep.sh", "--dry-run", "output/x"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                   text=True)
F.check(p.returncode == 0 and "--array=0-14" in p.stdout and "jobs/sweep_slurm.sbatch" in p.stdout,
        "submit_sweep.sh --dry-run prints the array job")
cases = [l.strip() for l in open("petsc-options/sweep/cases.txt") if l.strip() and not l.startswith("#")]
F.check(len(cases) == 15, "15 cases listed")
seen = set()
for c in cases:
    path = os.path.join("petsc-options/sweep", c)
    text = open(path).read() if os.path.exists(path) else ""
    al = re.search(r"^-alpha_deg (\S+)", text, re.M)
    H = re.search(r"^-buckle_height (\S+)", text, re.M)
    ok = al is not None and H is not None and c in p.stdout
    F.check(ok, "%s exists, in the dry run, alpha %s H %s" % (c, al and al.group(1), H and H.group(1)))
    if ok:
        seen.add((float(al.group(1)), round(float(H.group(1)), 6)))
expect = {(al, round(h, 6)) for al in (8.0, 12.0, 15.0) for h in (0, 1 / 24, 1 / 12, 1 / 8, 1 / 6)}
F.check(seen == expect, "the cases cover H in {0, 1/24, 1/12, 1/8, 1/6} x alpha in {8, 12, 15}")
# The convergence runner's case files exist (the reference case and its refined grids).
text = open("jobs/grid_convergence.sh").read()
names = re.search(r"for name in ([^;]+);", text).group(1).split()
F.check(len(names) == 3, "grid_convergence.sh runs the 3 grids: %s" % names)
for n in names:
    F.check(os.path.exists("petsc-options/%s.opts" % n), "petsc-options/%s.opts exists" % n)

# Options with commas and spaces through the dry run and the array task.
import shlex
import shutil
import tempfile

tmp = tempfile.mkdtemp(prefix="rf_jobs_")
extra = ["-probes", "3.0,0.5", "-max_steps", "5", "-io_note", "a b 'c'"]
p = subprocess.run(["jobs/submit_sweep.sh", "--dry-run", tmp + "/sweep"] + extra, stdout=subprocess.PIPE,
                   stderr=subprocess.STDOUT, text=True)
line = [l for l in p.stdout.splitlines() if l.startswith("  retina_a8_H0.opts: ")]
F.check(len(line) == 1, "the dry run prints the command of each case")
if line:
    words = shlex.split(line[0].split(": ", 1)[1])
    F.check(words[-len(extra):] == extra, "the dry run's command, as the shell reads it, ends with the options intact: %s"
            % words[-len(extra):])
F.check(not os.path.exists(tmp + "/sweep"), "the dry run writes nothing")
# The array task as SLURM runs it, with the options file submit_sweep.sh writes.
os.makedirs(tmp + "/sweep")
with open(tmp + "/sweep/sweep_extra.args", "w") as f:
    f.write("".join(x + "\n" for x in extra))
stub = tmp + "/app"
with open(stub, "w") as f:
    f.write("#!/bin/bash\nprintf '%s\\n' \"$@\" > " + tmp + "/args.txt\n")
os.chmod(stub, 0o755)
env = dict(rftest.ENV, SLURM_ARRAY_TASK_ID="0", RF_SWEEP_OUT=tmp + "/sweep", RF_SWEEP_EXTRA_FILE=tmp + "/sweep/sweep_extra.args",
           RF_APP=stub, RF_LAUNCHER="env", SLURM_NTASKS="2")
p = subprocess.run(["bash", "jobs/sweep_slurm.sbatch"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                   env=env, timeout=120)
got = open(tmp + "/args.txt").read().splitlines() if os.path.exists(tmp + "/args.txt") else []
F.check(got[-len(extra):] == extra and "-options_file" in got,
        "the array task passes the options intact to the application (status %d): %s" % (p.returncode, got[-len(extra):]))

# run_case.sh: settings recorded, a finished run skipped with what ended it, other settings refused.
d = tmp + "/case"
small = ["-grid_refine", "0.5", "-dt", "1e-3", "-run_monitor_interval", "0", "-io_field_dt", "0",
         "-io_initial_fields", "0", "-io_final_fields", "0"]
env = dict(rftest.ENV, RF_APP=os.path.abspath(a.app))
p = subprocess.run(["jobs/run_case.sh", "petsc-options/retina_H12_a8.opts", d, "1"] + small + ["-max_steps", "5"],
                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, timeout=600)
s = rftest.summary(d) if os.path.exists(d + "/summary.json") else {}
F.check(p.returncode == 0 and s.get("status") == "completed" and s.get("ended_by") == "max_steps",
        "a 5-step run completes, summary.json ended_by = %s" % s.get("ended_by"))
F.check(os.path.exists(d + "/run_case.args"), "run_case.sh records the run's settings in run_case.args")
p = subprocess.run(["jobs/run_case.sh", "petsc-options/retina_H12_a8.opts", d, "1"] + small + ["-max_steps", "5"],
                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, timeout=600)
F.check(p.returncode == 0 and "skipped" in p.stdout and "ended by max_steps" in p.stdout,
        "the same settings again: skipped, saying it ended by max_steps (%s)" % p.stdout.strip()[-90:])
before = open(d + "/timeseries.csv").read()
p = subprocess.run(["jobs/run_case.sh", "petsc-options/retina_H12_a8.opts", d, "1"] + small,
                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, timeout=600)
F.check(p.returncode == 1 and "other settings" in p.stdout and "-max_steps" in p.stdout
        and open(d + "/timeseries.csv").read() == before,
        "the study's settings into the smoke test's directory: refused (status %d), -max_steps named, files untouched"
        % p.returncode)
# jobs/dt_study.py's analysis on made-up runs
study = os.path.join(tmp, "dt_study")
for f in (1, 0.5, 0.25, 0.99, 1.01):
    dt = 5.2e-4 * f
    rd = os.path.join(study, "a8_H12_dt%.4g" % dt)
    os.makedirs(rd)
    with open(os.path.join(rd, "periods.csv"), "w") as out:
        out.write("period,hhat\n")
        for k in range(1, 15):  # periods 5-14 alternate by +-0.001 about the value
            out.write("%d,%.12g\n" % (k, 0.2 + 0.01 * f * f + (0.001 if k % 2 else -0.001)))
p = subprocess.run(["/usr/bin/python3", "jobs/dt_study.py", "--table-only", "--out", study, "--cases", "8:12",
                    "--periods", "14"],
                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
F.check(p.returncode == 0 and "limit 0.20000" in p.stdout and "(order 2.00)" in p.stdout,
        "dt_study.py: the Richardson limit 0.2 and order 2 of hhat = 0.2 + 0.01 (dt/dt0)^2")
rows = [l for l in p.stdout.splitlines() if l.startswith("| 8 |")]
want = {"0.00052": "+5.00 %", "0.00026": "+1.25 %", "0.00013": "+0.31 %"}
F.check(all(any(l.split("|")[3].strip() == dt and l.split("|")[7].strip() == ch for l in rows)
            for dt, ch in want.items()), "dt_study.py: each run's change against the limit (%s)" % rows)
F.check("noise floor (dt x 0.99, 1, 1.01) 0.19 %" in p.stdout, "dt_study.py: the noise floor from dt x 0.99 .. 1.01")
F.check(os.path.exists(os.path.join(study, "dt_study.md")), "dt_study.py writes dt_study.md")
shutil.rmtree(tmp)
F.exit()
