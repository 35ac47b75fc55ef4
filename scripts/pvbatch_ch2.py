"""ParaView 5.11 (pvbatch) peer for scripts/bench_vs_peers.sh: ch2 volume-rendered as a kdswap
scene file describes it, so both sides read one description of the scene:
- scenes/ch2.json, the demo scene (MRI preset in Lab, camera [-330,340,150] -> [0,-17,19], view up
  +Z, 30 deg, background 0.08,0.08,0.1, opacity unit distance 1);
- scenes/ch2-peer.json, ParaView's camera path (the first camera of shared/bench/pv_volbench.py,
  as shared/bench/vtk_volbench.py renders it; blue-white-red TF, black background).
Frame k has the scene's camera after k x Azimuth(--azimuth) (vtkCamera::Azimuth, about the view
up as given), as `kdswap render --frames N --orbit N*azimuth` has.

    xvfb-run -a -s "-screen 0 1024x1024x24 -noreset -ac" mpirun -np R pvbatch \\
        scripts/pvbatch_ch2.py [--scene scenes/ch2.json] [--frames 11] [--azimuth 10] \\
        [--size 512] [--out pv-last.png] [--first-png pv-first.png] [--json pv.json]

Timed per frame: Render + WaitForCompletion (glFinish on rank 0) alone; the first frame (pipeline
update, texture upload, shader build) is reported apart and the median is over the frames after
it. ParaView's first Render would reset the camera (paraview.simple does it once unless told
not to, and draws a smaller head); it is disabled. The images are taken after the timed
frames with SaveScreenshot, which renders again: the last frame, then the first camera.

The volume: 5.11's paraview.simple has no NIfTI reader, so the voxels are copied from the
.nii.gz into a headerless file in /tmp once and read as raw with the header's dimensions,
spacing and origin (qform offset, else the sform translation, as kdswap takes it): kdswap places
the volume at its NIfTI origin, and the scenes' cameras are in those coordinates.

Sample distance: ParaView's volume representation drives VTK's Smart mapper, which steps half a
voxel and exposes no setting; the scene's render.sample_distance is ignored (run kdswap at 0.5
to compare). The script prints which mapper ran (see "which mapper ran" below).
"""
import argparse, gzip, json, os, statistics, struct, sys, time

ap = argparse.ArgumentParser()
ap.add_argument("--scene", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                "..", "scenes", "ch2.json"))
ap.add_argument("--frames", type=int, default=11, help="frames in all, the first one untimed")
ap.add_argument("--azimuth", type=float, default=10.0, help="degrees of azimuth a frame")
ap.add_argument("--size", type=int, default=None, help="image side (default: the scene's)")
ap.add_argument("--mode", default="Smart", help="VolumeRenderingMode (default Smart)")
ap.add_argument("--out", default="pvbatch.png", help="the last frame's image")
ap.add_argument("--first-png", default=None, help="also the first frame's image")
ap.add_argument("--json", default=None, help="write the timings and settings here")
args = ap.parse_args()
if args.frames < 2:
    sys.exit("pvbatch_ch2.py: --frames: expected at least 2 (the first is not timed)")

# ---------------------------------------------------------------- the scene, as kdswap reads it
scene_path = os.path.abspath(args.scene)
scene_dir = os.path.dirname(scene_path)
repo = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
scene = json.load(open(scene_path))


def fail(what):
    sys.exit(f"pvbatch_ch2.py: {scene_path}: {what}")


tf = scene.get("transfer_function")
if isinstance(tf, str):
    named = os.path.join(repo, "presets", tf + ".json")
    tf_file = named if os.path.exists(named) else os.path.join(scene_dir, tf)
    tf = json.load(open(tf_file))
if isinstance(tf, list):
    tf = tf[0]  # a ParaView preset file holds a list of presets
if not isinstance(tf, dict) or "RGBPoints" not in tf or "Points" not in tf:
    fail("transfer_function: expected a preset name, file or object with RGBPoints and Points")
camera = scene.get("camera", {})
for key in ("position", "focal_point", "view_up"):
    if key not in camera:
        fail(f"camera.{key}: expected x,y,z (ParaView's reset camera is not reproduced here)")
render = scene.get("render", {})
image = scene.get("image", {})
size = [args.size, args.size] if args.size else image.get("size", [512, 512])
background = image.get("background", [0.0, 0.0, 0.0])
unit_distance = render.get("opacity_unit_distance")
nii = scene["volume"]["path"]
if not os.path.isabs(nii):
    nii = os.path.join(scene_dir, nii)

# ---------------------------------------------------------------- the voxels (NIfTI-1 -> raw)
with gzip.open(nii, "rb") if nii.endswith(".gz") else open(nii, "rb") as f:
    header = f.read(352)
    if struct.unpack("<i", header[0:4])[0] != 348:
        sys.exit(f"pvbatch_ch2.py: {nii}: expected a little-endian NIfTI-1 file")
    dim = struct.unpack("<8h", header[40:56])
    datatype = struct.unpack("<h", header[70:72])[0]
    pixdim = struct.unpack("<8f", header[76:108])
    vox_offset = int(struct.unpack("<f", header[108:112])[0])
    qform_code, sform_code = struct.unpack("<hh", header[252:256])
    qoffset = struct.unpack("<3f", header[268:280])
    srow_t = [struct.unpack("<4f", header[280 + 16 * i:296 + 16 * i])[3] for i in range(3)]
    types = {2: "unsigned char", 4: "short", 8: "int", 16: "float", 64: "double",
             256: "char", 512: "unsigned short", 768: "unsigned int"}
    if dim[0] != 3 or datatype not in types:
        sys.exit(f"pvbatch_ch2.py: {nii}: expected a 3-D scalar volume, got dim {dim[:4]} "
                 f"datatype {datatype}")
    origin = (list(qoffset) if qform_code > 0 else srow_t if sform_code > 0 else [0.0] * 3)
    raw = f"/tmp/kdswap-{os.path.basename(nii).split('.')[0]}.raw"
    if not os.path.exists(raw):
        f.read(vox_offset - 352)
        with open(raw + ".tmp", "wb") as out:
            out.write(f.read())
        os.replace(raw + ".tmp", raw)

from paraview.simple import *  # noqa: E402,F401,F403
import paraview.simple as pvs  # noqa: E402

pvs._DisableFirstRenderCameraReset()

reader = ImageReader(FileNames=[raw])
reader.DataScalarType = types[datatype]
reader.DataByteOrder = "LittleEndian"
reader.FileDimensionality = 3
reader.DataExtent = [0, dim[1] - 1, 0, dim[2] - 1, 0, dim[3] - 1]
reader.DataSpacing = [abs(v) for v in pixdim[1:4]]
reader.DataOrigin = origin
reader.ScalarArrayName = "scalars"

view = CreateRenderView()
view.ViewSize = size
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0  # else 5.11 draws the palette's background
view.Background = background
view.UseFXAA = 0
display = Show(reader, view)
display.SetRepresentationType("Volume")
display.VolumeRenderingMode = args.mode
ColorBy(display, ("POINTS", "scalars"))
lut = GetColorTransferFunction("scalars")
lut.AutomaticRescaleRangeMode = "Never"  # keep the preset's values, not the data range
lut.ColorSpace = tf.get("ColorSpace", "RGB")
lut.RGBPoints = tf["RGBPoints"]
pwf = GetOpacityTransferFunction("scalars")
pwf.Points = tf["Points"]
if unit_distance is not None:
    display.ScalarOpacityUnitDistance = unit_distance
view.CameraPosition = camera["position"]
view.CameraFocalPoint = camera["focal_point"]
view.CameraViewUp = camera["view_up"]
view.CameraViewAngle = camera.get("view_angle", 30)
view.CameraParallelProjection = 0
cam = GetActiveCamera()
rw = view.GetRenderWindow()


def camera_now():
    return dict(position=list(cam.GetPosition()), focal_point=list(cam.GetFocalPoint()),
                view_up=list(cam.GetViewUp()), view_angle=cam.GetViewAngle())


ranks = pvs.servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()

# ---------------------------------------------------------------- timed frames
camera0 = camera_now()
times = []
for k in range(args.frames):
    if k > 0:
        cam.Azimuth(args.azimuth)
    start = time.perf_counter()
    Render(view)
    rw.WaitForCompletion()
    times.append(time.perf_counter() - start)
camera_last = camera_now()

# ---------------------------------------------------------------- images (untimed)
# SaveScreenshot renders again; that render also shows which mapper draws (below).
renderer = view.GetRenderer()
shaders = []


def last_shader(obj, event):
    program = rw.GetShaderCache().GetLastShaderBound()
    shaders.append(program.GetFragmentShader().GetSource() if program else "")


probe = renderer.AddObserver("EndEvent", last_shader)
SaveScreenshot(args.out, view, ImageResolution=size, TransparentBackground=0)
renderer.RemoveObserver(probe)
if args.first_png:
    cam.SetPosition(*camera0["position"])
    cam.SetFocalPoint(*camera0["focal_point"])
    cam.SetViewUp(*camera0["view_up"])
    SaveScreenshot(args.first_png, view, ImageResolution=size, TransparentBackground=0)

# ---------------------------------------------------------------- which mapper ran (rank 0)
# 5.11 hands image data to a vtkMultiBlockVolumeMapper, which renders each block with a
# vtkSmartVolumeMapper of its own and exposes none of them, so their GetLastUsedRenderMode is
# out of reach. Two witnesses instead: the Smart mapper's own test (in Smart mode it takes the
# GPU ray caster when vtkGPUVolumeRayCastMapper::IsRenderSupported says yes for this window and
# property, else the CPU fixed-point one), and the last shader program the renderer bound in
# the screenshot's render: the GPU ray caster's fragment shader (vtkVolumeShaderComposer's
# g_dataPos) or not. With -np > 1 IceT pastes the composited image last, so the second witness
# sees only its program and says nothing.
names = {0: "Default", 1: "RayCast (vtkFixedPointVolumeRayCastMapper)",
         2: "GPU (vtkOpenGLGPUVolumeRayCastMapper)", 3: "OSPRay", 4: "Undefined"}
mapper = {}
try:
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401  (the OpenGL overrides)
    from vtkmodules.vtkRenderingVolume import vtkGPUVolumeRayCastMapper

    actor = display.GetClientSideObject().GetActiveRepresentation().GetActor()
    m = actor.GetMapper()
    mapper["mapper_class"] = m.GetClassName()
    if hasattr(m, "GetLastUsedRenderMode"):
        mode = m.GetLastUsedRenderMode()
        mapper["last_used_render_mode"] = f"{mode} {names.get(mode, '?')}"
    supported = bool(vtkGPUVolumeRayCastMapper().IsRenderSupported(rw, actor.GetProperty()))
    mapper["gpu_render_supported"] = supported
    if args.mode == "Smart":
        mapper["smart_choice"] = names[2] if supported else names[1]
    drew_gpu = bool(shaders) and "g_dataPos" in shaders[-1]
    mapper["last_shader"] = ("the GPU ray caster's (g_dataPos)" if drew_gpu
                             else "not the GPU ray caster's")
    if drew_gpu:
        mapper["ran"] = names[2]
    elif ranks > 1:
        mapper["ran"] = "unseen (IceT's paste binds the last program); Smart chooses " + \
            mapper.get("smart_choice", "?")
    else:
        mapper["ran"] = "not the GPU ray caster"
except Exception as e:  # pragma: no cover
    mapper["error"] = repr(e)
gl = {}
try:
    for line in rw.ReportCapabilities().splitlines():
        if line.startswith("OpenGL renderer") or line.startswith("OpenGL version"):
            key, value = line.split(":", 1)
            gl[key.strip()] = value.strip()
except Exception as e:  # pragma: no cover
    gl["error"] = repr(e)

median = statistics.median(times[1:])
print(f"pvbatch {os.path.basename(scene_path)} {size[0]}x{size[1]} -np {ranks}: median "
      f"{median:.4f} s a frame (Render + WaitForCompletion) over frames 1..{args.frames - 1} "
      f"(first {times[0]:.3f} s); {mapper.get('mapper_class')} ran "
      f"{mapper.get('last_used_render_mode', mapper.get('ran', '?'))}", flush=True)
result = dict(scene=scene_path, ranks=ranks, size=size, mode=args.mode,
              azimuth_per_frame=args.azimuth, first_frame_s=times[0], frame_times_s=times[1:],
              median_frame_s=median, camera_first_frame=camera0, camera_last_frame=camera_last,
              volume=dict(raw=raw, extent=[int(v) for v in reader.DataExtent], origin=origin,
                          spacing=[float(v) for v in reader.DataSpacing], type=types[datatype]),
              color_space=tf.get("ColorSpace", "RGB"),
              background=[float(v) for v in view.Background],
              opacity_unit_distance=float(display.ScalarOpacityUnitDistance),
              shade=int(display.Shade), png=args.out, first_png=args.first_png, gl=gl, **mapper)
if args.json:
    with open(args.json, "w") as f:
        json.dump(result, f, indent=1)
