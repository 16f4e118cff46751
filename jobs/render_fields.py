"""Renders one snapshot of fields.xmf offscreen with ParaView (pvbatch): the
vorticity of the fluid with the flaps and the wall (as in the paper's Fig. 3).

    pvbatch jobs/render_fields.py <run directory> <out.png> [snapshot index, default: the last]

(On a machine without a display: xvfb-run -a pvbatch ...). Reads fields.xmf
with ParaView's XDMF Reader; in the GUI the same: File > Open fields.xmf, XDMF
Reader (or Xdmf3 Reader S), Apply, colour by vorticity.
"""
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, Render, SaveScreenshot, Show,
                             XDMFReader)

run, png = sys.argv[1], sys.argv[2]
r = XDMFReader(FileNames=[run + "/fields.xmf"])
times = list(r.TimestepValues)
k = int(sys.argv[3]) if len(sys.argv) > 3 else len(times) - 1
t = times[k]
r.UpdatePipeline(t)
view = GetActiveViewOrCreate("RenderView")
view.ViewTime = t
view.ViewSize = [1400, 600]
view.OrientationAxesVisibility = 0
d = Show(r, view)
ColorBy(d, ("POINTS", "vorticity"))
lut = GetColorTransferFunction("vorticity")
lut.ApplyPreset("Cool to Warm", True)
lut.RescaleTransferFunction(-20.0, 20.0)
d.SetScalarBarVisibility(view, True)
view.CameraParallelProjection = 1
Render(view)  # the first render resets the camera: set it after
view.CameraFocalPoint = [3.0, 0.6, 0.0]
view.CameraPosition = [3.0, 0.6, 10.0]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraParallelScale = 0.65
SaveScreenshot(png, view, ImageResolution=[1400, 600])
print("rendered t = %.6g (snapshot %d of %d) to %s" % (t, k, len(times), png))
