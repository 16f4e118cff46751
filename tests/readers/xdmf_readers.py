"""fields.xmf through ParaView's own XDMF readers (run under pvpython).

A short run of the coarse retina case (20 steps, a snapshot every 10: 3
snapshots) on 2 ranks; then fields.xmf is opened with vtkXdmfReader (ParaView's
"XDMF Reader", Xdmf2) and vtkXdmf3Reader (the "Xdmf3 Reader S/T"). For each
reader and each of the 3 time steps: the blocks fluid, flap_left, flap_right
and wall are there with their point counts, every array has its number of
components (3 for vectors, 1 for scalars) and its values equal the HDF5
file's (fluid_velocity against /velocity, p, vorticity, flap_velocity,
flap_force, flap_tension, wall_force) to round-off.

Needs ParaView's Python (Debian: python3-paraview; scripts/setup-debian.sh
--readers installs it). Without it the test is skipped (exit 77), not passed.
"""
import os
import shutil
import subprocess
import sys

try:
    import numpy as np
    import h5py
    from vtkmodules.vtkIOXdmf2 import vtkXdmfReader
    from vtkmodules.vtkIOXdmf3 import vtkXdmf3Reader
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
    from vtkmodules.util.numpy_support import vtk_to_numpy
except ImportError as e:
    print("skipped: ParaView's XDMF readers are not available (%s); install python3-paraview "
          "(scripts/setup-debian.sh --readers) and run under pvpython" % e)
    sys.exit(77)

import rftest

# pvpython is itself an MPI singleton: the application's mpiexec must not see
# its PMIx and Open MPI variables (only the project's own settings stay).
keep = set(("OMPI_ALLOW_RUN_AS_ROOT", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "OMPI_MCA_rmaps_base_oversubscribe",
            "OMPI_MCA_odls_base_sigkill_timeout"))
for k in list(rftest.ENV):
    if (k.startswith("PMIX") or k.startswith("OMPI_")) and k not in keep:
        del rftest.ENV[k]
a = rftest.parse_args()
F = rftest.Failures()
opts = rftest.RETINA_COARSE_CONSTRAINT + ["-max_steps", "20", "-io_field_interval", "10"]
_, _, out = rftest.run(a, "readers", opts, ranks=2)
files = ["fields_%06d.h5" % k for k in range(3)]
F.check(all(os.path.exists(os.path.join(out, f)) for f in files), "3 snapshots written")
h5 = [h5py.File(os.path.join(out, f), "r") for f in files]
times = [float(h.attrs["time"]) for h in h5]


def blocks(obj):
    """(name or index, dataset) of the leaves of a multiblock, in order."""
    it = obj.NewIterator()
    it.InitTraversal()
    leaves = []
    while not it.IsDoneWithTraversal():
        leaves.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return leaves


def pd(ds, name):
    arr = ds.GetPointData().GetArray(name)
    return None if arr is None else vtk_to_numpy(arr)


for cls in (vtkXdmfReader, vtkXdmf3Reader):
    r = cls()
    r.SetFileName(os.path.join(out, "fields.xmf"))
    r.UpdateInformation()
    ts = r.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    F.check(ts is not None and len(ts) == 3 and max(abs(x - y) for x, y in zip(ts, times)) < 1e-12,
            "%s: 3 time steps at the snapshots' times %s" % (cls.__name__, ts))
    for k, t in enumerate(times):
        r.UpdateTimeStep(t)
        leaves = blocks(r.GetOutputDataObject(0))
        h = h5[k]
        ny, nx = h["p"].shape
        F.check(len(leaves) == 4, "%s step %d: 4 blocks (the fluid, 2 flaps, the wall): %d" % (cls.__name__, k, len(leaves)))
        if len(leaves) != 4:
            continue
        fluid, left, right, wall = leaves
        worst = 0.0
        ok = fluid.GetNumberOfPoints() == nx * ny
        for name, ref, nc in (("fluid_velocity", h["velocity"][()].reshape(-1, 3), 3),
                              ("p", h["p"][()].reshape(-1), 1), ("vorticity", h["vorticity"][()].reshape(-1), 1)):
            v = pd(fluid, name)
            ok = ok and v is not None and v.shape == ref.shape
            if ok:
                worst = max(worst, float(np.abs(v - ref).max()))
        xc = vtk_to_numpy(fluid.GetXCoordinates())
        ok = ok and np.allclose(xc, h["coordinates/x_centre"][()], rtol=0, atol=1e-14)
        F.check(ok and worst <= 1e-14, "%s step %d: fluid %d x %d points, fluid_velocity (3), p, vorticity equal "
                "the HDF5 file's (largest difference %.1e)" % (cls.__name__, k, nx, ny, worst))
        for ds, body in ((left, "flap_left"), (right, "flap_right"), (wall, "wall")):
            g = h["bodies/" + body]
            n = g["X"].shape[0]
            kind = body.split("_")[0]
            ok = ds.GetNumberOfPoints() == n
            pts = vtk_to_numpy(ds.GetPoints().GetData())
            worst = float(np.abs(pts[:, :2] - g["X"][()]).max()) if ok else 1.0
            names = []
            for arr in g:
                if arr == "X":
                    continue
                v = pd(ds, kind + "_" + arr)
                ref = g[arr][()]
                nc = 1 if ref.ndim == 1 else 3
                if v is None or (v.shape[1] if v.ndim == 2 else 1) != nc or len(v) != n:
                    ok = False
                    names.append(arr + " missing or misshapen")
                    continue
                worst = max(worst, float(np.abs((v[:, :2] if nc == 3 else v) - ref).max()))
                if nc == 3:
                    worst = max(worst, float(np.abs(v[:, 2]).max()))
                names.append(kind + "_" + arr)
            F.check(ok and worst <= 1e-14, "%s step %d: %s, %d points, %s equal the HDF5 file's (%.1e)"
                    % (cls.__name__, k, body, n, ", ".join(names), worst))
F.exit()
