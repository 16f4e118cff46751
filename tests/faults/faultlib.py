"""Helpers of the fault tier (tests/faults/): a small case on 2 ranks, runs
that can never hang (each under a wall-clock limit, the whole process group
killed when it passes), tmpfs mounts that are skipped where they are not
allowed."""
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import rftest  # noqa: E402

# The production case file on the grid half the paper's (180 x 38 cells): 40
# steps take about a second on 2 ranks.
SMALL = ["-options_file", "petsc-options/retina_H12_a8.opts", "-grid_refine", "0.5", "-run_monitor_interval", "0"]
LIMIT = 90  # seconds: a run that takes longer is taken to hang


def command(a, opts, out, ranks=2, strict=True):
    cmd = [a.app] + SMALL + opts + ["-output_dir", out] + (["-run_strict_options"] if strict else [])
    return ([a.mpiexec, "-n", str(ranks)] + cmd) if ranks > 1 else cmd


def launch(a, opts, out, ranks=2, cmd=None):
    """Starts a run in a session of its own (so that a hang can be ended by its process group)."""
    return subprocess.Popen(cmd or command(a, opts, out, ranks), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT,
                            env=rftest.ENV, text=True, start_new_session=True)


def finish(p, limit=LIMIT, pids=()):
    """(status, output) of a launched run; status None if it did not end within limit (it is then killed,
    with its descendants and pids, processes of it that may have left it, such as mpirun's ranks)."""
    try:
        text, _ = p.communicate(timeout=limit)
        return p.returncode, text
    except subprocess.TimeoutExpired:
        for q in list(pids) + descendants(p.pid):
            try:
                os.kill(q, signal.SIGKILL)
            except ProcessLookupError:
                pass
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        text, _ = p.communicate()
        return None, text


def run(a, opts, out, ranks=2, fresh=True, limit=LIMIT, cmd=None):
    if fresh:
        subprocess.run(["rm", "-rf", out])
    return finish(launch(a, opts, out, ranks, cmd), limit)


def errors(text):
    return [ln for ln in text.splitlines() if ln.startswith("retinaflaps: error:")]


def status_of(out):
    try:
        return rftest.summary(out)["status"]
    except (OSError, ValueError):
        return None


def rows_complete(path):
    """Whether every line of a CSV file has the header's number of fields, and none holds a NUL byte."""
    with open(path, "rb") as f:
        data = f.read()
    if b"\0" in data:
        return False
    lines = data.decode().splitlines()
    n = len(lines[0].split(","))
    return all(len(ln.split(",")) == n for ln in lines[1:])


def steps_column(path):
    header, rows = rftest.read_csv(path)
    k = header.index("step")
    return [int(r[k]) for r in rows]


def mount_tmpfs(path, size, readonly=False):
    """Mounts a tmpfs of `size` (e.g. "64k") at path; False (with a message) where that is not allowed."""
    os.makedirs(path, exist_ok=True)
    opts = "size=%s%s" % (size, ",ro" if readonly else "")
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", path], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        print("SKIP  cannot mount a tmpfs at %s (%s)" % (path, p.stdout.strip()))
        return False
    return True


def umount(path):
    subprocess.run(["umount", path], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def wait_for_rows(path, n, limit=60):
    t0 = time.time()
    while time.time() - t0 < limit:
        if os.path.exists(path):
            with open(path) as f:
                if len(f.readlines()) > n:
                    return True
        time.sleep(0.2)
    return False


def descendants(pid):
    """The PIDs of every process below pid (mpirun's ranks: Open MPI gives them process groups of their own)."""
    children = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open("/proc/%s/stat" % d) as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
                children.setdefault(ppid, []).append(int(d))
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for c in children.get(p, []):
            out.append(c)
            todo.append(c)
    return out


def kill_all(p, sig=signal.SIGKILL):
    """Sends sig to a launched run's processes: its ranks first, then its process group."""
    for c in descendants(p.pid):
        try:
            os.kill(c, sig)
        except ProcessLookupError:
            pass
    try:
        os.killpg(p.pid, sig)
    except ProcessLookupError:
        pass
