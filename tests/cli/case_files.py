"""Every case file shipped in petsc-options/ (and the sweep's) runs: 2 steps on
1 rank with -run_strict_options, so that a misspelt or removed option, a bad
value or a broken include in a case file is an error here and not in a user's
run. The included defaults (common.opts, pressure.opts) are not cases of their
own and are run through the files that include them. Each run must write
summary.json with status "completed" and the case the file names."""
import glob
import json
import os
import re

import rftest

INCLUDES = {"common.opts", "pressure.opts"}

a = rftest.parse_args()
F = rftest.Failures()
files = sorted(glob.glob("petsc-options/*.opts") + glob.glob("petsc-options/sweep/*.opts"))
files = [f for f in files if os.path.basename(f) not in INCLUDES]
F.check(len(files) >= 30, "%d case files found (the top level and the sweep's 15)" % len(files))
for path in files:
    name = os.path.relpath(path, "petsc-options").replace("/", "_")[:-5]
    status, out, d = rftest.run(a, name, ["-options_file", path, "-max_steps", "2", "-io_field_dt", "0",
                                          "-io_initial_fields", "0", "-io_final_fields", "0",
                                          "-io_checkpoint_final", "0", "-run_monitor_interval", "0"],
                                expect_ok=False)
    s = {}
    if status == 0 and os.path.exists(os.path.join(d, "summary.json")):
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
    m = re.search(r"case '(\w+)'", out)
    ok = status == 0 and s.get("status") == "completed" and m is not None and s.get("case") == m.group(1)
    F.check(ok, "%s: status %d, summary status %s, case %s" % (path, status, s.get("status"), s.get("case")))
    if not ok:
        print(out[-2000:])
F.exit()
