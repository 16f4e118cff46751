"""Two writers and stale branches on 2 ranks.
  1. While a run writes into a directory, a second `-restart latest` and a new
     run with -output_overwrite into it are refused (status 1), naming the
     holder's host and PID (the first run's rank 0); the first run's files
     are untouched by them.
  2. The first run killed (SIGKILL to its whole process group): its lock is
     stale, the next `-restart latest` takes it over with a message and
     continues without duplicated or missing rows.
  3. `-restart <older checkpoint>`: the newer checkpoints of the abandoned
     branch are moved into abandoned-<step>/ with a message; the next
     `-restart latest` continues the new branch, and timeseries.csv is
     bitwise identical to an uninterrupted run."""
import filecmp
import os
import re
import socket

import faultlib as fl
import rftest

a = rftest.parse_args()
F = rftest.Failures()

# 1. a second writer
d = os.path.join(a.workdir, "shared")
status, _ = fl.run(a, ["-max_steps", "20", "-io_field_interval", "0"], d)
F.check(status == 0, "a first part to step 20 (status %s)" % status)
# (its periods run out, not its periodic state: it must outlast the checks below)
first = fl.launch(a, ["-max_steps", "100000", "-run_until_periodic", "false", "-io_field_interval", "0",
                      "-io_timeseries_interval", "1", "-restart", "latest"], d)
try:
    F.check(fl.wait_for_rows(d + "/timeseries.csv", 40), "the first run writes rows")
    holder = open(d + "/.lock").read()
    m = re.match(r"host (\S+) pid (\d+)", holder)
    pid = int(m.group(2)) if m else -1
    alive = pid > 0 and os.path.exists("/proc/%d" % pid) and b"retinaflaps" in open("/proc/%d/cmdline" % pid, "rb").read()
    F.check(m is not None and m.group(1) == socket.gethostname() and alive,
            "the lock file names this host and the first run's rank 0: %r" % holder)
    for name, opts in (("restart latest", ["-restart", "latest"]), ("-output_overwrite", ["-output_overwrite"])):
        status, text = fl.run(a, ["-max_steps", "100000", "-io_field_interval", "0"] + opts, d, fresh=False)
        err = fl.errors(text)
        F.check(status == 1 and len(err) == 1 and "is in use by another run" in err[0]
                and ("host %s pid %d" % (socket.gethostname(), pid)) in err[0],
                "a second run (%s) is refused naming the holder: status %s, %s" % (name, status, err))
    F.check(first.poll() is None, "the first run is still running")
    F.check(fl.rows_complete(d + "/timeseries.csv"), "timeseries.csv: whole rows only while both were started")
finally:
    # 2. the first run killed: mpirun and its ranks at once
    fl.kill_all(first)
    fl.finish(first)
status, text = fl.run(a, ["-max_steps", "400", "-io_field_interval", "0", "-io_timeseries_interval", "1",
                          "-restart", "latest"], d, fresh=False)
F.check(status == 0 and "took over the stale lock" in text and "pid %d" % pid in text,
        "after a kill -9 the stale lock is taken over (status %s): %s"
        % (status, [ln for ln in text.splitlines() if "lock" in ln]))
steps = fl.steps_column(d + "/timeseries.csv")
F.check(fl.rows_complete(d + "/timeseries.csv") and steps == sorted(set(steps)) and steps[-1] == 400,
        "timeseries.csv: %d rows, steps increasing without duplicates to %d" % (len(steps), steps[-1]))

# 3. a restart from an older checkpoint
CK = ["-io_checkpoint_interval", "10", "-io_checkpoint_keep", "5", "-io_field_interval", "0"]
ref = os.path.join(a.workdir, "reference")
fl.run(a, CK + ["-max_steps", "40"], ref)
d = os.path.join(a.workdir, "branch")
fl.run(a, CK + ["-max_steps", "30"], d)
status, text = fl.run(a, CK + ["-max_steps", "20", "-restart", d + "/checkpoint_000000010.h5"], d, fresh=False)
aside = os.path.join(d, "abandoned-10")
F.check(status == 0 and "moved to %s/" % aside in text
        and sorted(os.listdir(aside)) == ["checkpoint_000000020.h5", "checkpoint_000000030.h5"],
        "restart from step 10: the abandoned branch's checkpoints 20 and 30 moved aside (status %s): %s"
        % (status, [ln for ln in text.splitlines() if "abandoned" in ln]))
status, text = fl.run(a, CK + ["-max_steps", "40", "-restart", "latest"], d, fresh=False)
F.check(status == 0 and "checkpoint_000000020.h5 at step 20" in text, "-restart latest continues the new branch")
F.check(fl.rows_complete(d + "/timeseries.csv")
        and filecmp.cmp(ref + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
        "timeseries.csv bitwise identical to the uninterrupted run (no NUL bytes, no missing steps)")
F.exit()
