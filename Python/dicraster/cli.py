"""The `dicraster` command line: `dicraster render --help`."""
import argparse
import math
import os
import signal
import sys
import warnings

import numpy as np

EPILOG = """\
examples:
  dicraster render --input results.e --displacement disp --speckle 4px \\
      --stereo-angle 25 --out images/
  dicraster render --input results.e --displacement disp --texture speckle.tiff \\
      --camera cam0.yaml --camera cam1.yaml --sub-sampling 2 --bit-depth 16 --out images/

Output: <out>/<camera>_<frame>.<ext> for every frame and camera, and <out>/<camera>.yaml, the
camera's calibration in OpenCV's cv::FileStorage layout; with --truth <image>_u.tiff and _v.tiff,
the displacement_px truth (32-bit float, pixels along columns and rows, NaN off the mesh). Grey
levels: intensity I becomes floor(clamp((I - lo) / (hi - lo), 0, 1) * (2^bits - 1) + 1/2), with
[lo, hi] = --scale, by default [0, full scale of the texture's type] (255 for an 8-bit texture,
65535 for 16-bit, 1 for float).
Sensor model (--shot-noise, --read-noise, --noise-gain, --full-well, --psf-sigma, --black-level):
applied to each rendered image, then quantised to --bit-depth: with the ideal grey level
G = I / hi * (2^bits - 1) (lo = 0), electrons e = gain * G (--noise-gain electrons per grey
level, or --full-well filled at the brightest level), e ~ Poisson(e), e = min(e, full well),
e += N(0, read noise^2), g = clamp(round(e / gain + black level), 0, 2^bits - 1); camera c of
frame f draws with the seed sensorSeed(--noise-seed, f, c). Without these options the images
are the ideal ones.
Every file is written under a temporary name and renamed when complete, then listed (size,
sha256) in <out>/dicraster-record.jsonl; a killed or interrupted run continues with --resume,
which keeps every listed file that is intact. <out>/manifest.json, written when all is done,
lists every file with its size and sha256, the software versions and the scene's parameters.
Ctrl-C (or SIGTERM) stops at the next tile, keeping the finished files (exit 130 / 143).
A render whose memory estimate exceeds what this machine has (MemAvailable, or less under a
cgroup memory limit) is refused before anything is written, naming both figures, the largest
camera and what to lower.
Exit status: 0 on success, 1 for bad input (the message says what), 2 for a usage error.
"""


class CLIError(Exception):
    """Bad input, reported as one line on stderr with exit status 1."""


def _triple(text):
    try:
        values = [float(v) for v in text.replace(" ", "").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z, got {text!r}") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z, got {text!r}")
    return values


def _coefficients(text):
    try:
        return [float(v) for v in text.replace(" ", "").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") \
            from None


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {text!r}") from None
    if w <= 0 or h <= 0:
        raise argparse.ArgumentTypeError(f"image size must be positive, got {text!r}")
    return w, h


def _speckle(text):
    value = text.lower().removesuffix("px").strip()
    try:
        d = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a diameter like 4px, got {text!r}") from None
    if not (math.isfinite(d) and d > 0):
        raise argparse.ArgumentTypeError(f"speckle diameter must be positive, got {text!r}")
    return d


def _scale(text):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected HI or LO,HI, got {text!r}") from None
    if len(values) not in (1, 2):
        raise argparse.ArgumentTypeError(f"expected HI or LO,HI, got {text!r}")
    return values[0] if len(values) == 1 else tuple(values)


def _memory_size(text):
    from .memory import parse_size

    try:
        return parse_size(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def parse_frames(spec, count):
    """Frame indices from "all" or a comma list of indices and inclusive ranges ("0,2,5-9")."""
    if spec is None or spec.strip().lower() == "all":
        return list(range(max(count, 1)))  # a mesh without time steps is one frame
    frames = []
    for part in spec.replace(" ", "").split(","):
        try:
            if "-" in part:
                a, b = (int(v) for v in part.split("-"))
                frames.extend(range(a, b + 1))
            else:
                frames.append(int(part))
        except ValueError:
            raise CLIError(f"--frames: cannot parse {part!r} (use e.g. 0,2,5-9 or all)") from None
    bad = [f for f in frames if not 0 <= f < max(count, 1)]
    if bad:
        raise CLIError(f"--frames: frame {bad[0]} does not exist (the input has "
                       f"{max(count, 1)} frames, 0-{max(count, 1) - 1})")
    return sorted(set(frames))


def build_parser():
    parser = argparse.ArgumentParser(
        prog="dicraster",
        description="Synthetic digital-image-correlation camera images of finite-element meshes.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    r = sub.add_parser(
        "render", epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
        help="render every frame of a mesh for every camera to image files",
        description="Render every time step of a deformed finite-element mesh, as each camera\n"
                    "sees it, to image files (one per frame and camera), with each camera's\n"
                    "OpenCV calibration file beside them.")
    g = r.add_argument_group("input")
    g.add_argument("--input", "-i", required=True, metavar="MESH",
                   help="mesh file: Exodus II (.e, .exo, .ex2; volume meshes are rendered by "
                        "their boundary surface), .vtu, .vtp, .vtk, .vtm, or a .pvd/.series "
                        "collection of one file per time step")
    g.add_argument("--displacement", "-d", metavar="ARRAY",
                   help="3-component point array of nodal displacements (an Exodus vector "
                        "disp_x/disp_y/disp_z is read as 'disp'); the mesh points must be the "
                        "reference configuration; omit to render the undeformed mesh")
    g.add_argument("--frames", metavar="LIST",
                   help="frames (time-step indices from 0) to render: 'all' (default) or e.g. "
                        "'0,2,5-9'; files keep the frame numbers of the full sequence")
    g = r.add_argument_group("texture (--texture or --speckle)")
    tex = g.add_mutually_exclusive_group(required=True)
    tex.add_argument("--texture", metavar="IMAGE",
                     help="speckle image file (TIFF, PNG, BMP, JPEG; grey or RGB, 8/16-bit or "
                          "float) mapped through the mesh's texture coordinates")
    tex.add_argument("--speckle", type=_speckle, metavar="DIAMETER",
                     help="generate a speckle texture (vtkDICSpeckleSource) with this mean "
                          "speckle diameter in texture pixels, e.g. 4px; the texture is sized "
                          "so that a texture pixel is about one pixel of camera 0")
    g.add_argument("--tcoords", metavar="ARRAY",
                   help="texture coordinate point array (default: the mesh's TCoords; a mesh "
                        "without any gets coordinates by projecting it onto its best-fit plane, "
                        "the texture's unit square covering its longer in-plane side)")
    g.add_argument("--interpolation", default=None, metavar="KERNEL",
                   choices=["nearest", "linear", "catmull-rom", "mitchell-netravali",
                            "cubic-bspline", "lanczos3", "quintic-bspline"],
                   help="texture reconstruction kernel: nearest, linear, catmull-rom, "
                        "mitchell-netravali, cubic-bspline, lanczos3, quintic-bspline "
                        "(default: the filter's, catmull-rom)")
    g.add_argument("--speckle-resolution", type=int, metavar="N",
                   help="generated texture size, N x N texture pixels (default: automatic)")
    g.add_argument("--speckle-fill", type=float, default=0.5, metavar="F",
                   help="fraction of the generated texture covered by speckles (default 0.5)")
    g.add_argument("--speckle-seed", type=int, default=1, metavar="SEED",
                   help="random seed of the generated speckle pattern (default 1)")
    g = r.add_argument_group("cameras (calibration files, or a stereo rig framing the mesh)")
    g.add_argument("--camera", "-c", action="append", metavar="YAML", default=[],
                   help="OpenCV calibration file (cv::FileStorage YAML: camera_matrix, "
                        "distortion_coefficients, R or rvec, T, image_width, image_height); "
                        "repeat for each camera; named after camera_name or the file name")
    g.add_argument("--stereo-angle", type=float, metavar="DEG",
                   help="instead of camera files: two cameras cam0 (left), cam1 (right) "
                        "symmetric about the view direction, optical axes DEG apart, both aimed "
                        "at the centre of the mesh's bounding box")
    g.add_argument("--standoff", type=float, metavar="DIST",
                   help="stereo rig: distance from each camera to the mesh centre, in mesh units "
                        "(default: the mesh fills about 90%% of the shorter image side)")
    g.add_argument("--baseline", type=float, metavar="DIST",
                   help="stereo rig: distance between the cameras, instead of --stereo-angle "
                        "(baseline = 2 standoff sin(angle/2))")
    g.add_argument("--view-direction", type=_triple, default=[0.0, 0.0, -1.0], metavar="X,Y,Z",
                   help="stereo rig: direction the rig looks in (default 0,0,-1: cameras on the "
                        "+z side of the mesh)")
    g.add_argument("--up", type=_triple, default=[0.0, 1.0, 0.0], metavar="X,Y,Z",
                   help="stereo rig: world direction shown as image up (default 0,1,0)")
    g.add_argument("--distortion", type=_coefficients, metavar="K1,K2,P1,P2[,K3]",
                   help="the stereo rig's lens distortion (OpenCV distCoeffs; default none)")
    g.add_argument("--image-size", type=_size, default=(2464, 2056), metavar="WxH",
                   help="stereo rig: sensor size in pixels (default 2464x2056)")
    g.add_argument("--focal-length", type=float, default=50.0, metavar="MM",
                   help="stereo rig: lens focal length in mm (default 50)")
    g.add_argument("--pixel-size", type=float, default=0.00345, metavar="MM",
                   help="stereo rig: pixel pitch in mm (default 0.00345)")
    g = r.add_argument_group("rendering and output")
    g.add_argument("--sub-sampling", type=int, default=2, metavar="S",
                   help="sub-samples per pixel axis, S x S per pixel, 1-16 (default 2)")
    g.add_argument("--max-geometric-error", type=float, default=0.0, metavar="PX",
                   help="largest geometric error allowed, in pixels; elements within it take a "
                        "cheaper (linear) pathway (default 0: exact)")
    g.add_argument("--background", type=float, default=0.0, metavar="VALUE",
                   help="intensity of pixels no element covers, in texture units (default 0)")
    g.add_argument("--threads", type=int, default=0, metavar="N",
                   help="rendering threads, 0 = all cores (default 0)")
    g.add_argument("--out", "-o", required=True, metavar="DIR",
                   help="output directory (created if missing)")
    g.add_argument("--format", choices=["tiff", "png", "bmp"], default="tiff",
                   help="image file format (default tiff; bmp is 8-bit only)")
    g.add_argument("--bit-depth", type=int, choices=range(8, 17), default=8, metavar="BITS",
                   help="grey-level bits per channel, 8-16 (default 8): 8-bit files for 8, "
                        "16-bit files holding 0 ... 2^BITS - 1 (unshifted) for 9-16")
    g.add_argument("--scale", type=_scale, metavar="HI|LO,HI",
                   help="intensities mapped to the darkest and brightest grey level (default "
                        "0 and the texture type's full scale; see below)")
    g.add_argument("--name-pattern", default="{camera}_{frame:04d}.{ext}", metavar="PATTERN",
                   help="image file names, Python format fields camera, index, frame, time, ext "
                        "(default {camera}_{frame:04d}.{ext})")
    g.add_argument("--truth", action="store_true",
                   help="also write each image's displacement_px truth as <image>_u.tiff and "
                        "_v.tiff (32-bit float, pixels, NaN off the mesh)")
    g.add_argument("--resume", action="store_true",
                   help="continue a killed or interrupted run into the same --out: files its "
                        "record lists with an unchanged size and sha256 are kept, the rest are "
                        "rendered (refused if the settings differ)")
    g.add_argument("--mpi", action="store_true",
                   help="under mpirun (mpirun -np N dicraster render --mpi ...): the ranks "
                        "share the frame x camera jobs (handed out on request), writing into "
                        "--out; rank 0 merges the record and writes the manifest; the files "
                        "are those of one process, bit for bit; --resume works on any number "
                        "of ranks. Without mpirun: one process")
    g.add_argument("--memory-budget", type=_memory_size, metavar="SIZE",
                   help="refuse (exit 1, before writing anything) when the memory estimate "
                        "exceeds SIZE, e.g. 4G, 512M (binary units) or a byte count")
    g.add_argument("--dry-run", action="store_true",
                   help="print the job count, the memory estimate (geometry, frames, per "
                        "thread, writing, total) and the memory available on this machine, and "
                        "exit without rendering or writing (exit 1 when it does not fit)")
    g.add_argument("--quiet", "-q", action="store_true",
                   help="no progress bar or summary")
    g = r.add_argument_group(
        "sensor model (camera noise and blur after rendering; each stage off unless given; the "
        "ADC quantises to --bit-depth)")
    g.add_argument("--psf-sigma", type=float, metavar="PX",
                   help="Gaussian point spread (defocus, diffraction), standard deviation in "
                        "pixels")
    g.add_argument("--noise-gain", type=float, metavar="E",
                   help="photo-electrons per grey level of the output files (e-/DN, the inverse "
                        "of a data sheet's system gain K); --shot-noise and --read-noise need it "
                        "or --full-well, which then fills at the brightest grey level")
    g.add_argument("--full-well", type=float, metavar="E",
                   help="full-well capacity in electrons: brighter pixels saturate")
    g.add_argument("--shot-noise", action="store_true",
                   help="Poisson photon shot noise on the electron count")
    g.add_argument("--read-noise", type=float, metavar="E",
                   help="Gaussian read noise, standard deviation in electrons")
    g.add_argument("--black-level", type=float, metavar="DN",
                   help="offset added to the grey levels (default 0)")
    g.add_argument("--noise-seed", type=int, default=0, metavar="SEED",
                   help="seed of the sensor noise (default 0); frame f of camera c draws with "
                        "sensorSeed(SEED, f, c), so every file is reproducible")
    w = sub.add_parser(
        "sweep", help="render a parameter study (a JSON sweep description) with a manifest "
                      "mapping each file to its parameters",
        description=sweep_doc(), formatter_class=argparse.RawDescriptionHelpFormatter)
    w.add_argument("sweep", metavar="SWEEP.json", help="the sweep description")
    w.add_argument("--out", "-o", metavar="DIR", help="output directory (default: the "
                   "description's \"out\")")
    w.add_argument("--mpi", action="store_true", help="under mpirun: the ranks share each "
                   "variant's jobs (as render --mpi)")
    w.add_argument("--resume", action="store_true", help="continue a killed sweep")
    w.add_argument("--quiet", "-q", action="store_true", help="no progress bars or summaries")
    return parser


def sweep_doc():
    from . import sweep

    return sweep.__doc__


def run_sweep(args):
    from . import sweep

    spec = sweep.load(args.sweep)
    out = args.out or spec.get("out")
    if not out:
        raise CLIError("no output directory: give --out or \"out\" in the sweep description")
    path = sweep.run(spec, out, mpi=args.mpi, resume=args.resume, quiet=args.quiet)
    if path and not args.quiet:
        print(f"dicraster: sweep of {len(sweep.variants(spec))} variants finished; manifest "
              f"{path}", file=sys.stderr)
    return 0


# --option -> SensorModel field; each given one turns the sensor model on.
SENSOR_OPTIONS = {"psf_sigma": "psf_sigma_px", "noise_gain": "electrons_per_dn",
                  "full_well": "full_well_electrons", "read_noise": "read_noise_electrons",
                  "black_level": "black_level"}


def sensor_options(args):
    """The SensorModel fields the sensor options give, or None when none is given."""
    sensor = {}
    for option, field in SENSOR_OPTIONS.items():
        value = getattr(args, option)
        if value is None:
            continue
        if not (math.isfinite(value) and value >= 0):
            raise CLIError(f"--{option.replace('_', '-')} must be finite and >= 0, got {value}")
        sensor[field] = value
    if args.shot_noise:
        sensor["shot_noise"] = True
    if not sensor:
        return None
    if args.noise_seed < 0:
        raise CLIError(f"--noise-seed must be >= 0, got {args.noise_seed}")
    sensor["seed"] = args.noise_seed
    return sensor


def load_cameras(paths):
    from . import vtkDICCamera
    from .vtkerrors import ErrorCollector

    cameras = []
    for path in paths:
        if not os.path.isfile(path):
            raise CLIError(f"camera file not found: {path}")
        cam = vtkDICCamera()
        errors = ErrorCollector(cam)  # GetLastError() has the message; keep stderr to one line
        ok = cam.ReadOpenCVFile(path)
        errors.close()
        if not ok:
            raise CLIError(f"bad camera file {path}: {cam.GetLastError() or 'unreadable'}")
        if cam.GetName() in (None, "", "camera"):
            cam.SetName(os.path.splitext(os.path.basename(path))[0])
        cameras.append(cam)
    return cameras


def mesh_frame(points, view, up):
    """Centre of the bounding box, the half-extent across the view axis and along it."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2.0
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])]) - centre
    view = np.asarray(view, float) / np.linalg.norm(view)
    along = corners @ view
    across = np.linalg.norm(corners - np.outer(along, view), axis=1)
    return centre, float(across.max()), float(np.abs(along).max())


def stereo_cameras(args, points):
    from .rig import stereo_angle_from_baseline, stereo_rig

    w, h = args.image_size
    if args.focal_length <= 0 or args.pixel_size <= 0:
        raise CLIError("--focal-length and --pixel-size must be positive")
    f = args.focal_length / args.pixel_size
    centre, across, along = mesh_frame(points, args.view_direction, args.up)
    standoff = args.standoff
    if standoff is None:
        # The bounding box (of the mesh across the view axis) spans 90 % of the shorter side.
        half_fov = math.atan((min(w, h) / 2.0) / f)
        standoff = max(across, 1e-12) / 0.9 / math.tan(half_fov) + along
    angle = args.stereo_angle
    if angle is None:
        angle = stereo_angle_from_baseline(standoff, args.baseline)
    return stereo_rig(standoff, angle, baseline=args.baseline if args.stereo_angle else None,
                      target=centre, image_size=(w, h), focal_length_mm=args.focal_length,
                      pixel_size_mm=args.pixel_size, up=args.up,
                      view_direction=args.view_direction, distortion=args.distortion)


def make_speckle(diameter, resolution, fill, seed, bit_depth):
    """vtkDICSpeckleSource of `resolution` x `resolution` texture pixels, 8-bit for 8-bit output
    files and 16-bit for deeper ones so that no grey levels are lost in between."""
    from . import vtkDICSpeckleSource

    if not 0.0 < fill < 1.0:
        raise CLIError(f"--speckle-fill must be in (0, 1), got {fill}")
    source = vtkDICSpeckleSource()
    source.SetDimensions(resolution, resolution)
    source.SetSpeckleDiameter(diameter)
    source.SetFillFraction(fill)
    source.SetSeed(seed)
    if bit_depth > 8:
        source.SetOutputScalarTypeToUnsignedShort()
    else:
        source.SetOutputScalarTypeToUnsignedChar()
    return source


def auto_speckle_resolution(points, camera):
    """Texture pixels per side so that one texture pixel is about one pixel of `camera` at the
    mesh: the mesh's longest bounding-box side over the camera's pixel footprint there."""
    R = np.array(camera.GetRotation()).reshape(3, 3)
    t = np.array(camera.GetTranslation())
    eye = -R.T @ t
    lo, hi = points.min(axis=0), points.max(axis=0)
    distance = np.linalg.norm((lo + hi) / 2.0 - eye)
    footprint = distance / camera.GetIntrinsics()[0]
    return int(min(max(round(float((hi - lo).max()) / footprint), 64), 8192))


def run_render(args):
    from . import readers
    from .render import check_time_steps, render_sequence
    from .vtkerrors import ErrorCollector
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonDataModel import vtkDataSet

    if not (1 <= args.sub_sampling <= 16):
        raise CLIError(f"--sub-sampling must be 1-16, got {args.sub_sampling}")
    if not (args.max_geometric_error >= 0.0):  # also refuses NaN
        raise CLIError(f"--max-geometric-error must be >= 0 pixels, got {args.max_geometric_error}")
    if args.threads < 0:
        raise CLIError(f"--threads must be >= 0, got {args.threads}")
    if args.camera and (args.stereo_angle is not None or args.baseline is not None):
        raise CLIError("give either --camera files or --stereo-angle/--baseline, not both")
    if not args.camera and args.stereo_angle is None and args.baseline is None:
        raise CLIError("no cameras: give --camera FILE (repeatable) or --stereo-angle DEG")
    if args.texture is not None and not os.path.isfile(args.texture):
        raise CLIError(f"texture file not found: {args.texture}")
    sensor = sensor_options(args)
    cameras = load_cameras(args.camera) if args.camera else None

    mesh = readers.read_mesh(args.input)
    steps = readers.time_steps_of(mesh)
    check_time_steps(steps, args.input)
    frames = parse_frames(args.frames, len(steps))
    errors = ErrorCollector(mesh, getattr(mesh, "reader", None))
    mesh.UpdateTimeStep(steps[frames[0]]) if steps else mesh.Update()
    errors.raise_if_any(f"cannot read {args.input}")
    data = mesh.GetOutputDataObject(0)
    if not isinstance(data, vtkDataSet) or data.GetNumberOfCells() == 0:
        raise CLIError(f"{args.input}: the mesh has no cells")
    pd = data.GetPointData()
    if args.displacement:
        disp = pd.GetArray(args.displacement)
        present = [pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())]
        if disp is None:
            raise CLIError(f"{args.input}: no point array {args.displacement!r} to use as "
                           f"displacement (point arrays: {', '.join(present) or 'none'})")
        if disp.GetNumberOfComponents() != 3:
            raise CLIError(f"{args.input}: displacement array {args.displacement!r} has "
                           f"{disp.GetNumberOfComponents()} components, needs 3")
    points = numpy_support.vtk_to_numpy(data.GetPoints().GetData()).astype(float)

    source = mesh
    options = {}
    if args.tcoords:
        if pd.GetArray(args.tcoords) is None:
            raise CLIError(f"{args.input}: no point array {args.tcoords!r} for --tcoords")
        options["texture_coordinates_array_name"] = args.tcoords
    elif pd.GetTCoords() is None:
        source = readers.planar_texture_coordinates(mesh)

    if cameras is None:
        try:
            cameras = stereo_cameras(args, points)
        except ValueError as e:
            raise CLIError(f"stereo rig: {e}") from None
    texture = args.texture
    if args.speckle is not None:
        resolution = args.speckle_resolution or auto_speckle_resolution(points, cameras[0])
        if resolution <= 0:
            raise CLIError("--speckle-resolution must be positive")
        texture = make_speckle(args.speckle, resolution, args.speckle_fill, args.speckle_seed,
                               args.bit_depth)
    if args.interpolation:
        options["texture_interpolation"] = args.interpolation.replace("-", "_")
    times = [steps[f] for f in frames] if steps else None
    common = dict(displacement=args.displacement, texture=texture, subsampling=args.sub_sampling,
                  bit_depth=args.bit_depth, truth=args.truth, threads=args.threads,
                  background=args.background, maximum_geometric_error=args.max_geometric_error,
                  **options)
    if args.dry_run:
        return dry_run(args, source, cameras, frames, common)
    run_info = {"command": ["dicraster", *sys.argv[1:]], "mesh": os.path.abspath(args.input),
                "cwd": os.getcwd()}
    written = render_sequence(source, cameras, args.out, time_steps=times, format=args.format,
                              scale=args.scale, name_pattern=args.name_pattern,
                              progress=not args.quiet, resume=args.resume,
                              memory_budget=args.memory_budget, run_info=run_info,
                              sensor=sensor, distribute=args.mpi, **common)
    if not args.quiet and getattr(written, "distribution", True) is not None:  # rank 0 only
        jobs = len(frames) * len(cameras)
        spread = getattr(written, "distribution", None)
        images = sum(r["jobs"] for r in spread["per_rank"]) if spread else written.rendered
        note = f" ({jobs - images} already finished, kept)" if args.resume else ""
        print(f"dicraster: wrote {images} images{note} ({len(frames)} frames x {len(cameras)} "
              f"cameras){' with truth' if args.truth else ''}"
              f"{' with the sensor model' if sensor else ''} and {len(cameras)} calibration "
              f"files to {args.out}; manifest {written.manifest}", file=sys.stderr)
    return 0


def dry_run(args, source, cameras, frames, common):
    """--dry-run: what the render would do and need, on stdout; nothing is written."""
    from .memory import describe, format_bytes, over_budget_message
    from .render import estimate_memory

    parts = estimate_memory(source, cameras, **common)
    sizes = ", ".join(f"{c.GetName()} {c.GetImageSize()[0]}x{c.GetImageSize()[1]}"
                      for c in cameras)
    print(f"dicraster: dry run, nothing rendered or written\n"
          f"jobs: {len(frames) * len(cameras)} ({len(frames)} frames x {len(cameras)} "
          f"cameras: {sizes}), sub-sampling {args.sub_sampling}, "
          f"threads {parts['threads']}{', with truth' if args.truth else ''}\n"
          "memory estimate (eq. 37 plus writing; frames are rendered and written one at a time, "
          "so it does not grow with their number):")
    print("\n".join(describe(parts)))
    from .memory import available, insufficient_message

    free = available()
    if free is not None:
        print(f"available on this machine: {format_bytes(free)} ({free} bytes)")
        if parts["total"] > free:
            raise CLIError(insufficient_message(parts, free, cameras, args.truth,
                                                args.sub_sampling))
    if args.memory_budget is not None:
        if parts["total"] > args.memory_budget:
            raise CLIError(over_budget_message(parts, args.memory_budget))
        print(f"within the memory budget of {format_bytes(args.memory_budget)} "
              f"({args.memory_budget} bytes)")
    return 0


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"dicraster: warning: {' '.join(str(message).split())}", file=sys.stderr)


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    from .vtkerrors import silence_vtk_output

    silence_vtk_output()
    warnings.showwarning = _show_warning
    try:
        if args.command == "render":
            return run_render(args)
        if args.command == "sweep":
            return run_sweep(args)
    except KeyboardInterrupt as e:
        # 128 + the signal: what a shell reports for a command the signal ended.
        signum = getattr(e, "signum", signal.SIGINT)
        print(f"dicraster: {e or 'interrupted'}", file=sys.stderr)
        return 128 + int(signum)
    except (CLIError, ValueError, TypeError, OSError, RuntimeError, ImportError) as e:
        message = " ".join(str(e).split()) or type(e).__name__
        print(f"dicraster: error: {message}", file=sys.stderr)
        return 1
    except MemoryError:  # past the estimate's check (render_sequence refuses what cannot fit)
        print("dicraster: error: out of memory; lower --image-size, --sub-sampling or "
              "--threads, or render fewer cameras per run (see --dry-run)", file=sys.stderr)
        return 1
    return 2


if __name__ == "__main__":
    sys.exit(main())
