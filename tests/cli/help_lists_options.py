"""-help lists every option of the application, and docs/OPTIONS.md documents
every one of them (and nothing that does not exist).

The application's own options are those whose -help line names their
documentation, "(docs/OPTIONS.md)"; no line of the application's ends in
"(None)" (PETSc's tag for an option without a manual page: only PETSc's and
hypre's own options, -pressure_pc_hypre_*, -mat_*, may have it), and no
default printed is a denormal or an uninitialised value (|x| < 1e-300, x != 0).
"""
import re
import subprocess

import rftest

a = rftest.parse_args()
F = rftest.Failures()
p = subprocess.run([a.app, "-help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV, text=True,
                   timeout=120)
F.check(p.returncode == 0, "-help exits with status 0 (got %d)" % p.returncode)
listed = set(re.findall(r"^\s+(-[a-z][a-z0-9_]*)\b.*\(docs/OPTIONS\.md\)\s*$", p.stdout, re.M))
listed = {o for o in listed if not o.startswith("-pressure_")}  # checked with PETSc's solver options below
none = [o for o in re.findall(r"^\s+(-[a-z][a-z0-9_]*)\b.*\(None\)\s*$", p.stdout, re.M)
        if not o.startswith(("-pressure_pc_hypre", "-pressure_ksp_", "-mat_", "-vec_", "-dm_"))]
F.check(not none, "no option of the application is tagged (None) by -help: %s" % none[:10])
tiny = [v for v in re.findall(r"<(?:now )?([-+]?[0-9.][-+0-9.eE]*)[ :>]", p.stdout) if 0 < abs(float(v)) < 1e-300]
F.check(not tiny, "no default printed from uninitialised memory: %s" % tiny[:5])
doc = open("docs/OPTIONS.md").read()
documented = set(re.findall(r"^\| `(-[a-z][a-z0-9_]*)`", doc, re.M))
documented.discard("-run_traceback")  # read before the options blocks, not listed by -help
# The application's own -pressure_ options are documented with PETSc's; check they are listed.
for name in sorted(o for o in documented if o.startswith("-pressure_")):
    F.check(re.search(r"^\s+" + name + r"\b", p.stdout, re.M) is not None, "%s is listed by -help" % name)
documented = {o for o in documented if not o.startswith("-pressure_")}
F.check(len(listed) > 20, "-help lists the application's options (%d found)" % len(listed))
for name in sorted(listed - documented):
    F.check(False, "%s is listed by -help but not documented in docs/OPTIONS.md" % name)
for name in sorted(documented - listed):
    F.check(False, "%s is documented but -help does not list it" % name)
F.check(listed == documented, "-help and docs/OPTIONS.md agree on %d options" % len(listed))
F.exit()
