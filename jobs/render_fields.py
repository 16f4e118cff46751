"""Renders one snapshot of fields.xmf offscreen with ParaView (pvbatch): the
vorticity of the fluid, the flaps and the wall, as in the paper's Fig. 3.

    pvbatch jobs/render_fields.py <run directory> <out.png> [time index, default: the last]

Reads fields.xmf with ParaView's Xdmf3 reader; the same steps in the GUI:
File > Open fields.xmf (Xdmf3 Reader S), colour by vorticity, Extract Block
for the bodies.
"""
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, GetColorTransferFunction, Render,
                             SaveScreenshot, Show, Xdmf3ReaderS)

run, png = sys.argv[1], sys.argv[2]
r = Xdmf3ReaderS(FileName=run + "/fields.xmf")
times = list(r.TimestepValues)
k = int(sys.argv[3]) if len(sys.argv) > 3 else len(times) - 1
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = times[k]
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1400, 600]
view.OrientationAxesVisibility = 0
d = Show(r, view)
ColorBy(d, ("POINTS", "vorticity"))
lut = GetColorTransferFunction("vorticity")
lut.ApplyPreset("Cool to Warm", True)
lut.RescaleTransferFunction(-10.0, 10.0)
d.SetScalarBarVisibility(view, True)
Render(view)  # the first render resets the camera: set it after
view.CameraPosition = [3.0, 0.6, 10.0]
view.CameraFocalPoint = [3.0, 0.6, 0.0]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraParallelProjection = 1
view.CameraParallelScale = 0.65
Render(view)
SaveScreenshot(png, view, ImageResolution=[1400, 600])
print("rendered t = %g (snapshot %d of %d) to %s" % (times[k], k, len(times), png))
