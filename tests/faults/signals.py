"""Stops through mpirun on 2 ranks, with jobs/mpirun_stop_safe.sh as the
launcher (Open MPI's mpirun alone turns SIGTERM, SIGINT and SIGHUP into an
abort: status 1, and on a second signal the ranks are killed before their
checkpoint). Each of SIGTERM, SIGINT, SIGHUP, SIGUSR1, SIGUSR2, once or twice,
to the launcher, to its process group, to a rank, to mpirun itself (once:
a second signal to mpirun itself is Open MPI's immediate kill), and GNU
timeout (which signals the process and its group) must end with a checkpoint
written at the end of a step, summary.json "interrupted", and status 3 (124
under timeout without --preserve-status, as timeout reports). The run
stopped by a double SIGINT continues with -restart latest to the result of an
uninterrupted run."""
import filecmp
import os
import re
import shutil
import signal
import time

import faultlib as fl
import rftest

a = rftest.parse_args()
F = rftest.Failures()
here = os.path.dirname(os.path.abspath(__file__))
wrapper = os.path.join(os.path.dirname(os.path.dirname(here)), "jobs", "mpirun_stop_safe.sh")
# Long enough for every stop: a signal to mpirun itself reaches the ranks only
# after mpirun's kill delay (10 s, jobs/mpirun_stop_safe.sh), and the small
# case ends by its periodic state after about 10 s, so it runs its periods.
LONG = ["-max_steps", "100000", "-run_until_periodic", "false", "-io_field_interval", "0",
        "-io_timeseries_interval", "1"]


def launcher_cmd(out, opts=LONG):
    return [wrapper, "-n", "2", a.app] + fl.SMALL + opts + ["-output_dir", out, "-run_strict_options"]


def trial(name, sig, target, times=1, prefix=None, expect=3):
    out = os.path.join(a.workdir, name)
    shutil.rmtree(out, ignore_errors=True)
    cmd = (prefix or []) + launcher_cmd(out)
    p = fl.launch(a, [], out, cmd=cmd)
    started = fl.wait_for_rows(out + "/timeseries.csv", 20)
    kids = fl.descendants(p.pid)
    if prefix is None:
        mpirun = [k for k in kids if open("/proc/%d/cmdline" % k, "rb").read().startswith(b"mpirun")]
        ranks = [k for k in kids if open("/proc/%d/cmdline" % k, "rb").read().startswith(a.app.encode())]
        for k in range(times):
            try:
                if target == "launcher":
                    os.kill(p.pid, sig)
                elif target == "group":
                    os.killpg(p.pid, sig)
                elif target == "rank":
                    os.kill(ranks[-1], sig)
                elif target == "mpirun":
                    os.kill(mpirun[0], sig)
            except ProcessLookupError:  # the second signal after the run had ended
                pass
            time.sleep(0.1)
    status, text = fl.finish(p, 60, kids)
    m = re.search(r"checkpoint written at step (\d+)", text)
    step = int(m.group(1)) if m else -1
    ck = os.path.exists(out + "/checkpoint_%09d.h5" % step)
    st = fl.status_of(out) or ""
    F.check(started and status == expect and ck and st.startswith("interrupted"),
            "%s: status %s == %d, checkpoint at step %d %s, summary %r"
            % (name, status, expect, step, "written" if ck else "MISSING", st[:40]))
    return out, step


for s in ("SIGTERM", "SIGINT", "SIGHUP", "SIGUSR1", "SIGUSR2"):
    trial(s.lower() + "_launcher", getattr(signal, s), "launcher")
for s in ("SIGTERM", "SIGINT"):
    trial(s.lower() + "_twice_launcher", getattr(signal, s), "launcher", times=2)
trial("sigterm_twice_group", signal.SIGTERM, "group", times=2)
trial("sighup_group", signal.SIGHUP, "group")
trial("sigterm_twice_rank", signal.SIGTERM, "rank", times=2)
trial("sigusr1_mpirun", signal.SIGUSR1, "mpirun")
trial("sigterm_mpirun", signal.SIGTERM, "mpirun")
trial("timeout_preserve_status", None, None, prefix=["timeout", "--preserve-status", "-s", "TERM", "4"])
trial("timeout", None, None, prefix=["timeout", "4"], expect=124)
out, step = trial("sigint_twice_group", signal.SIGINT, "group", times=2)

# The double SIGINT's checkpoint continues exactly.
C = ["-io_field_interval", "0", "-io_timeseries_interval", "1"]
status, _ = fl.run(a, C + ["-max_steps", str(step + 20), "-restart", "latest"], out, fresh=False)
ref = os.path.join(a.workdir, "reference")
status2, _ = fl.run(a, C + ["-max_steps", str(step + 20)], ref)
F.check(status == 0 and status2 == 0 and filecmp.cmp(ref + "/timeseries.csv", out + "/timeseries.csv", shallow=False),
        "restart after the double SIGINT: timeseries.csv identical to an uninterrupted run to step %d" % (step + 20))
F.exit()
