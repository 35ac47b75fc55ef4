"""ParaView baseline for docs/PERFORMANCE.md: the demo scene (ch2, MRI preset, same camera and
image size, opacity unit distance 1) volume-rendered by pvbatch over a 36-frame orbit.
Prints the median seconds per frame (render + screenshot) and writes the last frame.

    mpirun -np R pvbatch scripts/pvbatch_ch2.py [--size 512] [--frames 36] [--out pv.png]

ParaView reads a headerless copy of ch2 (made here from the .nii.gz, since 5.11 has no NIfTI
reader in paraview.simple); its GPU ray caster chooses its own sample distance.
"""
import argparse, gzip, json, os, statistics, sys, time
from paraview.simple import *  # noqa: F401,F403

ap = argparse.ArgumentParser()
ap.add_argument("--size", type=int, default=512)
ap.add_argument("--frames", type=int, default=36)
ap.add_argument("--out", default="pvbatch.png")
args = ap.parse_args()

here = os.path.dirname(os.path.abspath(__file__))
raw = "/tmp/kdswap-ch2.raw"
if not os.path.exists(raw):
    data = gzip.open("/usr/share/mricron/templates/ch2.nii.gz").read()
    with open(raw + ".tmp", "wb") as f:
        f.write(data[352:])
    os.replace(raw + ".tmp", raw)
preset = json.load(open(os.path.join(here, "..", "presets", "mri.json")))[0]

reader = ImageReader(FileNames=[raw])
reader.DataScalarType = "unsigned char"
reader.DataExtent = [0, 180, 0, 216, 0, 180]
reader.DataOrigin = [-90, -125, -71]
view = CreateRenderView()
view.ViewSize = [args.size, args.size]
view.OrientationAxesVisibility = 0
view.Background = [0.08, 0.08, 0.1]
display = Show(reader, view)
display.SetRepresentationType("Volume")
ColorBy(display, ("POINTS", "ImageFile"))
lut = GetColorTransferFunction("ImageFile")
lut.ColorSpace = preset["ColorSpace"]
lut.RGBPoints = preset["RGBPoints"]
pwf = GetOpacityTransferFunction("ImageFile")
pwf.Points = preset["Points"]
display.ScalarOpacityUnitDistance = 1.0
view.CameraPosition = [-330, 340, 150]
view.CameraFocalPoint = [0, -17, 19]
view.CameraViewUp = [0, 0, 1]
view.CameraViewAngle = 30
camera = GetActiveCamera()

times = []
for frame in range(args.frames):
    start = time.perf_counter()
    Render(view)
    SaveScreenshot(args.out, view, ImageResolution=[args.size, args.size])
    times.append(time.perf_counter() - start)
    camera.Azimuth(360.0 / args.frames)
print(f"pvbatch ch2 {args.size}x{args.size}: median {statistics.median(times):.3f} s a frame "
      f"over {args.frames} frames (first {times[0]:.3f} s)")
