"""Fuzz the options: every option of docs/OPTIONS.md with malformed and extreme
values, and malformed options files. Each run must end cleanly: exit status 0
(the value was acceptable), 1 (bad input) or 2 (a failed run), never a crash or
a hang (60 s timeout); a non-zero exit prints exactly one "retinaflaps: error:"
line and no PETSc traceback; a non-numeric value for a numeric or boolean option
is exit status 1 and its message names the option.
"""
import os
import re
import subprocess

import rftest

a = rftest.parse_args()
F = rftest.Failures()
doc = open("docs/OPTIONS.md").read()
rows = re.findall(r"^\| `(-[a-z][a-z0-9_]*)` \| ([^|]*) \| ([^|]*) \|", doc, re.M)
skip = {"-case", "-output_dir", "-restart", "-run_traceback", "-run_strict_options", "-output_overwrite"}
case_of = lambda o: ("cantilever" if o.startswith("-cantilever") else "hanging_chain" if o.startswith("-chain") else
                     "retina")
base = {"retina": ["-case", "retina", "-dt", "5e-4", "-max_steps", "0"],
        "cantilever": ["-case", "cantilever", "-dt", "0.01", "-max_steps", "0"],
        "hanging_chain": ["-case", "hanging_chain", "-dt", "0.01", "-max_steps", "0"]}
string_options = {"-ib_kernel", "-probes"}
work = os.path.join(a.workdir, "fuzz")


FIXED = [("-run_monitor_interval", "0"), ("-io_initial_fields", "0"), ("-io_final_fields", "0"),
         ("-io_checkpoint_final", "0")]


def launch(k, args):
    """Runs one attempt in a directory of its own; returns (status, output) or None if it hung."""
    out = os.path.join(work, "run_%d" % (k % 2))
    fixed = [x for key, v in FIXED if key not in args for x in (key, v)]  # a later duplicate would win
    cmd = [a.app] + args + ["-output_dir", out, "-output_overwrite", "-run_strict_options"] + fixed
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV, timeout=60)
    except subprocess.TimeoutExpired:
        return None
    return p.returncode, p.stdout.decode("utf-8", "replace")


def judge(label, result, expect_named):
    if result is None:
        F.check(False, "%s: hung (60 s)" % label)
        return
    status, text = result
    errors = [l for l in text.splitlines() if l.startswith("retinaflaps: error:")]
    clean = status in (0, 1, 2) and "PETSC ERROR" not in text and (status == 0 or len(errors) == 1)
    if not clean or expect_named:
        ok = clean and (not expect_named or (status == 1 and expect_named in (errors[0] if errors else "")))
        F.check(ok, "%s: status %d, %s" % (label, status, errors[:1] or text[-200:].replace("\n", " ")))


names = [r[0] for r in rows if r[0] not in skip]
F.check(len(names) > 60, "%d options from docs/OPTIONS.md" % len(names))
attempts = []
for name in names:
    b = base[case_of(name)]
    for value in ("abc", "-1e300", "1e300", "nan"):
        named = name if value == "abc" and name not in string_options else None
        attempts.append(("%s %s" % (name, value), b + [name, value], named))
    attempts.append(("%s (no value)" % name, b + [name], None))
# Two at a time (1-rank runs, one per core), judged in order; attempts k and
# k + 1 write into different directories (launch: run_<k mod 2>), and each
# worker takes the next attempt only after its previous one ended.
import concurrent.futures
import threading

slots = [threading.Lock(), threading.Lock()]


def guarded(k, args):
    with slots[k % 2]:
        return launch(k, args)


with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
    results = list(pool.map(lambda ka: guarded(ka[0], ka[1][1]), enumerate(attempts)))
for (label, _, named), result in zip(attempts, results):
    judge(label, result, named)
count = len(attempts)
print("%d option runs" % count)

# Malformed options files.
os.makedirs(work, exist_ok=True)
files = {
    "truncated": ("-case retina\n-dt", "option -dt needs a value"),
    "unknown key": ("-case retina\n-dt 5e-4\n-max_steps 0\n-grid_nz 3\n", "not used"),
    "wrong type": ("-case retina\n-dt 5e-4\n-max_steps 0\n-grid_nx 1.5\n", "-grid_nx"),
    "binary": (bytes(range(256)).decode("latin-1"), "not a text file"),
    "nested missing": ("-options_file /nonexistent/x.opts\n", "cannot read the options file"),
}
for label, (content, pattern) in files.items():
    path = os.path.join(work, label.replace(" ", "_") + ".opts")
    with open(path, "w", encoding="latin-1") as f:
        f.write(content)
    out = os.path.join(work, "run")
    p = subprocess.run([a.app, "-options_file", path, "-output_dir", out, "-output_overwrite", "-run_strict_options"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV, timeout=60)
    text = p.stdout.decode("utf-8", "replace")
    F.check(p.returncode == 1 and pattern in text and "PETSC ERROR" not in text,
            "options file, %s: status %d, %s" % (label, p.returncode,
                                                  [l for l in text.splitlines() if "error" in l][:1]))
d = os.path.join(work, "a_directory.opts")
os.makedirs(d, exist_ok=True)
p = subprocess.run([a.app, "-options_file", d], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV,
                   timeout=60)
F.check(p.returncode == 1 and b"is a directory" in p.stdout, "options file that is a directory: status %d" % p.returncode)
F.exit()
