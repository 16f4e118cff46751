"""Every case file shipped in petsc-options/ (and the sweep's) runs: 2 steps on
1 rank with -run_strict_options, so that a misspelt or removed option, a bad
value or a broken include in a case file is an error here and not in a user's
run. The included file paper_scheme.opts is not a case of its
own and are run through the files that include them. Each run must write
summary.json with status "completed" and the case the file sets: the last
-case along its chain of -options_file includes, read here from the files
themselves."""
import glob
import json
import os

import rftest

INCLUDES = {"paper_scheme.opts"}


def case_of(path):
    """The last -case in the file and its includes, in the order they are read (None if none)."""
    case = None
    for line in open(path):
        w = line.split()
        if len(w) >= 2 and w[0] == "-options_file":
            case = case_of(w[1]) or case
        elif len(w) >= 2 and w[0] == "-case":
            case = w[1]
    return case


a = rftest.parse_args()
F = rftest.Failures()
files = sorted(glob.glob("petsc-options/*.opts") + glob.glob("petsc-options/sweep/*.opts"))
files = [f for f in files if os.path.basename(f) not in INCLUDES]
n_sweep = sum(1 for f in files if os.path.dirname(f).endswith("sweep"))
F.check(len(files) >= 27 and n_sweep == 15, "%d case files found (the top level's %d and the sweep's %d, 15 expected)"
        % (len(files), len(files) - n_sweep, n_sweep))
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
    case = case_of(path)
    ok = status == 0 and s.get("status") == "completed" and case is not None and s.get("case") == case
    F.check(ok, "%s: status %d, summary status %s, case %s (the file sets %s)"
            % (path, status, s.get("status"), s.get("case"), case))
    if not ok:
        print(out[-2000:])
F.exit()
