"""Damaged checkpoints on 2 ranks. A run writes checkpoints at steps 10, 20
and 30; the newest is then truncated, emptied, zeroed, overwritten with random
bytes, given a NaN in /fluid/u, or one flipped bit in /fluid/u. For each:
  - `-restart latest` skips it, saying which and why, continues from step 20
    and ends with timeseries.csv bitwise identical to an uninterrupted run;
  - `-restart <that file>` is one error line naming the file (status 1), with
    no HDF5 error dump.
With every checkpoint damaged, `-restart latest` is one error line (status 1)."""
import filecmp
import os
import shutil

import h5py
import numpy as np

import faultlib as fl
import rftest

a = rftest.parse_args()
F = rftest.Failures()
CK = ["-io_checkpoint_interval", "10", "-io_checkpoint_keep", "5", "-io_field_interval", "0"]
ref = os.path.join(a.workdir, "reference")
status, _ = fl.run(a, CK + ["-max_steps", "40"], ref)
F.check(status == 0, "uninterrupted run to step 40 (status %s)" % status)
base = os.path.join(a.workdir, "base")
status, _ = fl.run(a, CK + ["-max_steps", "30"], base)
F.check(status == 0 and os.path.exists(base + "/checkpoint_000000030.h5"), "a run with checkpoints at 10, 20, 30")


def truncate(p):
    os.truncate(p, os.path.getsize(p) // 2)


def empty(p):
    open(p, "wb").close()


def zero(p):
    n = os.path.getsize(p)
    with open(p, "wb") as f:
        f.write(b"\0" * n)


def random_bytes(p):
    n = os.path.getsize(p)
    with open(p, "wb") as f:
        f.write(np.random.default_rng(1).bytes(n))


def nan_in_u(p):
    with h5py.File(p, "r+") as f:
        u = f["fluid/u"][()]
        u.flat[123] = np.nan
        f["fluid/u"][...] = u


def flipped_bit(p):
    with h5py.File(p, "r+") as f:
        u = f["fluid/u"][()]
        u.view(np.uint64).flat[123] ^= np.uint64(1 << 40)
        f["fluid/u"][...] = u


damages = [("truncated", truncate, "not a readable HDF5 file"), ("empty", empty, "not a readable HDF5 file"),
           ("zeroed", zero, "not a readable HDF5 file"), ("random_bytes", random_bytes, "not a readable HDF5 file"),
           ("nan_in_u", nan_in_u, "/fluid/u holds a value that is not finite"),
           ("flipped_bit", flipped_bit, "the checksum of /fluid/u does not match")]
for name, damage, reason in damages:
    d = os.path.join(a.workdir, name)
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(base, d)
    newest = os.path.join(d, "checkpoint_000000030.h5")
    damage(newest)
    status, text = fl.run(a, ["-max_steps", "40", "-restart", newest], d, fresh=False)
    err = fl.errors(text)
    F.check(status == 1 and len(err) == 1 and newest in err[0] and reason in err[0] and "HDF5-DIAG" not in text,
            "%s: -restart <file>: status %s, one line naming the file and why: %s" % (name, status, err))
    status, text = fl.run(a, CK + ["-max_steps", "40", "-restart", "latest"], d, fresh=False)
    skipped = [ln for ln in text.splitlines() if ln.startswith("restart: skipping")]
    F.check(status == 0 and len(skipped) == 1 and newest in skipped[0] and reason in skipped[0]
            and "checkpoint_000000020.h5 at step 20" in text and "HDF5-DIAG" not in text,
            "%s: -restart latest skips it and continues from step 20 (status %s): %s" % (name, status, skipped))
    F.check(filecmp.cmp(ref + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
            "%s: timeseries.csv bitwise identical to the uninterrupted run" % name)

d = os.path.join(a.workdir, "all_damaged")
shutil.rmtree(d, ignore_errors=True)
shutil.copytree(base, d)
for s in (10, 20, 30):
    truncate(os.path.join(d, "checkpoint_%09d.h5" % s))
status, text = fl.run(a, ["-max_steps", "40", "-restart", "latest"], d, fresh=False)
err = fl.errors(text)
F.check(status == 1 and len(err) == 1 and "no checkpoint in" in err[0] and "can be used" in err[0],
        "every checkpoint damaged: status %s, one error line: %s" % (status, [e[:160] for e in err]))
F.check(open(d + "/timeseries.csv", "rb").read() == open(base + "/timeseries.csv", "rb").read(),
        "every checkpoint damaged: timeseries.csv untouched")
F.exit()
