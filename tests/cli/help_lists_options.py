"""-help lists every option of the application, and docs/OPTIONS.md documents
every one of them (and nothing that does not exist).

The application's own options are those printed by -help without a PETSc
manual page, i.e. ending in "(None)", apart from the -pressure_ solver options
(PETSc's and hypre's, documented by PETSc).
"""
import re
import subprocess

import rftest

a = rftest.parse_args()
F = rftest.Failures()
p = subprocess.run([a.app, "-help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV, text=True,
                   timeout=120)
F.check(p.returncode == 0, "-help exits with status 0 (got %d)" % p.returncode)
listed = set(re.findall(r"^\s+(-[a-z][a-z0-9_]*)\b.*\(None\)\s*$", p.stdout, re.M))
listed = {o for o in listed if not o.startswith(("-pressure_", "-mat_", "-vec_", "-dm_"))}  # PETSc's solver options (hypre prints "(None)" too)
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
