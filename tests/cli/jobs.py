"""The job scripts: every script in jobs/ parses (bash -n), the sweep's dry run
prints the array submission for the 15 cases, every case file it names exists
and sets the case's alpha and H, and the convergence runner's case files exist."""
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
# The convergence runner's case files exist and refine / change dt of the reference case.
text = open("jobs/grid_convergence.sh").read()
names = re.search(r"for name in ([^;]+);", text).group(1).split()
F.check(len(names) == 4, "grid_convergence.sh runs 4 cases: %s" % names)
for n in names:
    F.check(os.path.exists("petsc-options/%s.opts" % n), "petsc-options/%s.opts exists" % n)
F.exit()
