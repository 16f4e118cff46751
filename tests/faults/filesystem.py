"""Faults of the file system on 2 ranks: a full disk during an HDF5 snapshot,
during the CSV rows, during a checkpoint (then space freed and the run
continued), an existing output directory that cannot be written (a read-only
mount), the same at a restart. Each must end on every
rank at once (no hang) with one error line naming the file and the system's
reason; a failed run leaves summary.json saying "failed" (or, when even that
cannot be written, not "completed"), whole rows only, no temporary file.

The faults are small tmpfs mounts: skipped (exit 77) where mounting is not
allowed."""
import os

import faultlib as fl
import rftest

a = rftest.parse_args()
F = rftest.Failures()
mnt = os.path.join(a.workdir, "mnt")
fl.umount(mnt)
if not fl.mount_tmpfs(mnt, "1300k"):
    raise SystemExit(77)
try:
    # 1. the disk fills during the third snapshot (each is 512 kB)
    out = os.path.join(mnt, "snap")
    status, text = fl.run(a, ["-max_steps", "40", "-io_field_interval", "5"], out)
    err = fl.errors(text)
    F.check(status == 2, "full disk at a snapshot: exit status %s == 2 (no hang)" % status)
    F.check(len(err) == 1 and "fields_000002.h5" in err[0] and "No space left on device" in err[0],
            "one error line naming the snapshot and the reason: %s" % err)
    st = fl.status_of(out)
    F.check(st is not None and st.startswith("failed: ") and "No space left" in st, "summary.json: %s" % st)
    F.check(not any(f.endswith(".tmp") for f in os.listdir(out)), "no temporary file left: %s" % os.listdir(out))
    F.check(fl.rows_complete(os.path.join(out, "timeseries.csv")), "timeseries.csv: whole rows only")
finally:
    fl.umount(mnt)

if fl.mount_tmpfs(mnt, "64k"):
    try:
        # 2. the disk fills during the rows of timeseries.csv (no snapshot, no checkpoint)
        out = os.path.join(mnt, "csv")
        status, text = fl.run(a, ["-max_steps", "400", "-io_timeseries_interval", "1", "-io_initial_fields", "false",
                                  "-io_final_fields", "false", "-io_checkpoint_final", "false", "-io_field_dt", "0"],
                              out)
        err = fl.errors(text)
        F.check(status == 2, "full disk in timeseries.csv: exit status %s == 2" % status)
        F.check(len(err) == 1 and "timeseries.csv" in err[0] and "No space left on device" in err[0],
                "one error line naming timeseries.csv and the reason: %s" % err)
        st = fl.status_of(out)
        F.check(st is not None and not st.startswith("completed"), "summary.json does not say completed: %s" % st)
        steps = fl.steps_column(os.path.join(out, "timeseries.csv"))
        F.check(fl.rows_complete(os.path.join(out, "timeseries.csv")) and steps == list(range(len(steps))),
                "timeseries.csv: %d whole rows, steps 0..%d without a gap" % (len(steps), len(steps) - 1))
    finally:
        fl.umount(mnt)

if fl.mount_tmpfs(mnt, "1000k"):
    try:
        # 3. the disk fills during the third checkpoint (each about 370 kB); space is freed; the run continues
        out = os.path.join(mnt, "ckpt")
        CK = ["-io_checkpoint_interval", "10", "-io_checkpoint_keep", "5", "-io_field_interval", "0",
              "-io_initial_fields", "false", "-io_final_fields", "false"]
        status, text = fl.run(a, CK + ["-max_steps", "40"], out)
        err = fl.errors(text)
        F.check(status == 2 and len(err) == 1 and "checkpoint_000000030.h5.tmp" in err[0]
                and "No space left on device" in err[0],
                "full disk at a checkpoint: status %s, one line naming it: %s" % (status, err))
        files = sorted(os.listdir(out))
        F.check("checkpoint_000000020.h5" in files and not any(f.endswith(".tmp") for f in files),
                "the earlier checkpoints intact, no temporary file: %s" % files)
        F.check(not (fl.status_of(out) or "").startswith("completed"), "summary.json: %s" % fl.status_of(out))
        r = os.system("mount -o remount,size=4m %s" % mnt)
        ref = os.path.join(a.workdir, "reference")
        fl.run(a, CK + ["-max_steps", "40"], ref)
        if r != 0:
            print("SKIP  cannot grow the tmpfs at %s" % mnt)
        else:
            status, text = fl.run(a, CK + ["-max_steps", "40", "-restart", "latest"], out, fresh=False)
            same = open(ref + "/timeseries.csv", "rb").read() == open(out + "/timeseries.csv", "rb").read()
            F.check(status == 0 and "checkpoint_000000020.h5 at step 20" in text and same,
                    "space freed: -restart latest continues from step 20 to the uninterrupted run's "
                    "timeseries.csv (status %s, identical %s)" % (status, same))
    finally:
        fl.umount(mnt)

if fl.mount_tmpfs(mnt, "1m", readonly=True):
    try:
        # 4. an existing directory that refuses files
        status, text = fl.run(a, ["-max_steps", "4"], mnt, fresh=False)
        err = fl.errors(text)
        F.check(status == 1 and len(err) == 1 and "cannot write into the output directory" in err[0]
                and "Read-only file system" in err[0], "a read-only -output_dir: status %s, %s" % (status, err))
    finally:
        fl.umount(mnt)

if fl.mount_tmpfs(mnt, "4m"):
    try:
        # 5. the same at a restart: the file system became read-only since
        out = os.path.join(mnt, "ro_restart")
        status, _ = fl.run(a, ["-max_steps", "20"], out)
        F.check(status == 0, "a run to restart (status %s)" % status)
        os.sync()
        r = os.system("mount -o remount,ro %s" % mnt)
        if r != 0:
            print("SKIP  cannot remount %s read-only" % mnt)
        else:
            status, text = fl.run(a, ["-max_steps", "40", "-restart", "latest"], out, fresh=False)
            err = fl.errors(text)
            F.check(status == 1 and len(err) == 1 and "Read-only file system" in err[0],
                    "restart on a read-only file system: status %s, %s" % (status, err))
    finally:
        fl.umount(mnt)
F.exit()
