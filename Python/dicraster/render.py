"""render_sequence: every time step x camera of a mesh to image files plus calibration files,
resumable, interruptible and with a manifest (manifest.py); estimate_memory: what it needs."""
import contextlib
import math
import os
import warnings

from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkImageData, vtkMultiBlockDataSet
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm

from .DICRasterFilters import vtkDICCamera, vtkDICRasterFilter
from . import manifest as mf
from . import memory
from . import sensor as sm
from .images import EXTENSIONS, FORMATS, check_bit_depth, dn_to_grey, full_scale_of, \
    grey_range, image_to_numpy, temporary_name, to_grey_levels, write_float_tiff, write_image
from .progress import InterruptGuard, progress_bar
from .readers import time_steps_of
from .vtkerrors import ErrorCollector, VTKError

# filter_options keywords that are not simply the snake_case of a vtkDICRasterFilter setter.
ALIASES = {
    "threads": "NumberOfThreads",
    "background": "BackgroundValue",
    "truth_arrays": "OutputTruthArrays",
    "interpolation": "TextureInterpolation",
    "texture_coordinates": "TextureCoordinatesArrayName",
    "tcoords": "TextureCoordinatesArrayName",
    "nodal_array": "NodalArrayName",
}


def _camel(key):
    return ALIASES.get(key) or "".join(part[:1].upper() + part[1:] for part in key.split("_"))


def apply_filter_option(filt, key, value):
    """filt.Set<Key>(value) for a snake_case `key` (ALIASES for the short forms). A string value
    names an enumerator when the filter has one (shading="texture" -> SHADING_TEXTURE,
    texture_interpolation="linear" -> LINEAR, or a Set<Key>To<Value>() method); a tuple goes to a
    vector setter as is, else as separate arguments. Raises TypeError for an option the filter
    does not have or a value it does not take."""
    name = _camel(key)
    setter = getattr(filt, "Set" + name, None)
    if setter is None:
        raise TypeError(f"vtkDICRasterFilter has no option {key!r} (no Set{name})")
    if isinstance(value, str):
        word = value.strip().replace("-", "_").replace(" ", "_")
        to = getattr(filt, f"Set{name}To{_camel(word.lower())}", None)
        if to is not None:
            to()
            return
        parts = "".join("_" + c if c.isupper() else c for c in name).strip("_").upper().split("_")
        # SHADING_TEXTURE for Shading, ANALYTIC_CONSTANT for AnalyticFunction, DOMAIN_PARENT for
        # AnalyticDomain, LINEAR for TextureInterpolation: any run of the setter's words.
        prefixes = ["_".join(parts[i:j]) + "_" for i in range(len(parts))
                    for j in range(len(parts), i, -1)] + [""]
        for constant in (prefix + word.upper() for prefix in prefixes):
            if isinstance(getattr(filt, constant, None), int):
                setter(getattr(filt, constant))
                return
    try:
        setter(value)  # also vtkSetVectorMacro setters, which take the tuple
    except TypeError as e:
        if not isinstance(value, (tuple, list)):
            raise TypeError(f"option {key}={value!r}: {e}") from None
        try:
            setter(*value)
        except TypeError as e:
            raise TypeError(f"option {key}={value!r}: {e}") from None


def _as_algorithm(obj, what):
    if isinstance(obj, vtkAlgorithm):
        return obj, None
    if isinstance(obj, vtkDataObject):
        return None, obj
    raise TypeError(f"{what} must be a VTK algorithm or data object, got {type(obj).__name__}")


def read_texture(path):
    """A texture image file (TIFF, PNG, BMP, JPEG, ...) as a vtkImageData, VTK's convention."""
    from vtkmodules.vtkIOImage import vtkImageReader2Factory

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"texture file not found: {path}")
    reader = vtkImageReader2Factory.CreateImageReader2(path)
    if reader is None:
        raise ValueError(f"{path}: not an image format VTK reads (TIFF, PNG, BMP, JPEG, ...)")
    reader.SetFileName(path)
    errors = ErrorCollector(reader)
    reader.Update()
    errors.raise_if_any(f"cannot read texture {path}")
    img = reader.GetOutput()
    if img is None or img.GetNumberOfPoints() == 0 or img.GetPointData().GetScalars() is None:
        raise ValueError(f"{path}: the texture image is empty")
    return img


def camera_names(cameras):
    """Each camera's Name, or cam0, cam1, ... when a name is missing, left at vtkDICCamera's
    default "camera", or repeated (the files would overwrite each other)."""
    names = [(c.GetName() if hasattr(c, "GetName") else None) or "" for c in cameras]
    names = ["" if n == "camera" else n for n in names]
    if any(not n for n in names) or len(set(names)) != len(names):
        names = [f"cam{i}" for i in range(len(cameras))]
    for n in names:
        if os.sep in n or n in (".", ".."):
            raise ValueError(f"camera name {n!r} cannot be used in a file name")
    return names


def frame_numbers(all_steps, steps):
    """Frame number of each requested time: its index in the source's TIME_STEPS (so a subset
    keeps the numbers of the full sequence), else its index in `steps`."""
    numbers = []
    for k, t in enumerate(steps):
        match = [i for i, s in enumerate(all_steps)
                 if t is not None and math.isclose(s, t, rel_tol=1e-12, abs_tol=1e-12)]
        numbers.append(match[0] if match else k)
    return numbers


class RenderedFiles(list):
    """render_sequence's list of paths, with `kept`: the names a resumed run found finished (and
    did not render again), `manifest`: the manifest's path (None without one), and `rendered`:
    how many frame-camera jobs this run rendered."""

    def __init__(self, paths, kept, manifest, rendered):
        super().__init__(paths)
        self.kept = kept
        self.manifest = manifest
        self.rendered = rendered


class MemoryBudgetError(ValueError):
    """The render would need more memory than the budget allows, even streamed to disk."""


class InsufficientMemoryError(MemoryBudgetError):
    """The render would need more memory than this machine has (memory.available), even streamed
    to disk: refused before anything is written."""


def _camera_list(cameras):
    if isinstance(cameras, vtkDICCamera):
        cameras = [cameras]
    cameras = list(cameras)
    if not cameras or not all(isinstance(c, vtkDICCamera) for c in cameras):
        raise TypeError("cameras must be one or more vtkDICCamera")
    return cameras


def _setup(source, cameras, displacement, texture, subsampling, truth, filter_options):
    """vtkDICRasterFilter set up for a render: (filter, its ErrorCollector, the source as an
    algorithm or a data object, the texture's full scale, the texture image)."""
    filt = vtkDICRasterFilter()
    errors = ErrorCollector(filt)
    algorithm, data = _as_algorithm(source, "source")
    if algorithm is not None:
        filt.SetInputConnection(0, algorithm.GetOutputPort())
        errors.watch(algorithm)
        errors.watch(getattr(algorithm, "reader", None))
    else:
        filt.SetInputData(0, data)
    full_scale, tex_img = 1.0, None
    if texture is not None:
        if isinstance(texture, (str, os.PathLike)):
            texture = read_texture(texture)
        tex_alg, tex_img = _as_algorithm(texture, "texture")
        if tex_alg is not None:
            errors.watch(tex_alg)
            tex_alg.Update()
            errors.raise_if_any("texture")
            tex_img = tex_alg.GetOutputDataObject(0)
            filt.SetInputConnection(1, tex_alg.GetOutputPort())
        else:
            filt.SetInputData(1, tex_img)
        if not isinstance(tex_img, vtkImageData) or tex_img.GetPointData().GetScalars() is None:
            raise ValueError("the texture must be a vtkImageData with point scalars")
        full_scale = full_scale_of(tex_img.GetScalarType())
        if "shading" not in filter_options:
            filt.SetShading(filt.SHADING_TEXTURE)
    filt.SetSubSampling(int(subsampling))
    if displacement:
        filt.SetDisplacementArrayName(displacement)
    filt.SetOutputTruthArrays(bool(truth))
    for key, value in filter_options.items():
        apply_filter_option(filt, key, value)
    for cam in cameras:
        filt.AddCamera(cam)
    return filt, errors, algorithm, data, full_scale, tex_img


def _estimate(filt, errors, cameras, bit_depth, truth):
    errors.clear()
    try:
        parts = memory.estimate(filt, cameras, bit_depth, truth)
    except RuntimeError:
        errors.raise_if_any("estimating the memory")
        raise
    errors.raise_if_any("estimating the memory")
    return parts


def estimate_memory(source, cameras, displacement=None, texture=None, subsampling=2,
                    bit_depth=8, truth=False, **filter_options):
    """The memory render_sequence with the same arguments needs, in bytes: a dict with geometry
    (the scene's arrays and one job's prepared elements and bins), frames (the images of one
    frame the filter holds), per_thread and threads (the workers' tile buffers), writing (what
    render_sequence holds while writing an image) and total, the sum (per_thread times
    threads). vtkDICRasterFilter.EstimateMemory (eq. 37, Core's estimateMemory) gives all but
    writing. A sequence is rendered and written frame by frame, so this holds for any number of
    frames. Reads the source (not rendering anything); raises like render_sequence."""
    cameras = _camera_list(cameras)
    filt, errors, *_ = _setup(source, cameras, displacement, texture, subsampling, truth,
                              filter_options)
    try:
        return _estimate(filt, errors, cameras, bit_depth, truth)
    finally:
        errors.close()


def _budget_bytes(budget):
    if isinstance(budget, str):
        return memory.parse_size(budget)
    if not isinstance(budget, (int, float)) or not budget >= 1:
        raise ValueError(f"memory_budget must be a positive number of bytes or a size like "
                         f"'4G', got {budget!r}")
    return int(budget)


def _write_calibration(cam, path):
    tmp = temporary_name(path)
    try:
        if not cam.WriteOpenCVFile(tmp):
            raise ValueError(f"camera {cam.GetName()}: {cam.GetLastError()}")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def start_run(plan, record, out_dir):
    """What a run does before rendering: removes the temporaries and the manifest a killed run
    left and writes the calibration files that are not finished."""
    record.remove_stale_temporaries(plan.outputs + [mf.RECORD, mf.MANIFEST])
    mf.remove_manifest(out_dir)  # present only while it describes a complete run
    for cam, name, file in zip(plan.cameras, plan.names, plan.calibrations):
        if not record.done(file):
            path = _write_calibration(cam, os.path.join(out_dir, file))
            record.add(path, write=False, kind="calibration", camera=name)


@contextlib.contextmanager
def _no_calibrations_without_images(plan, record, out_dir, created):
    """A run that fails (or is interrupted) before its first image is recorded leaves nothing
    that looks like a result: the calibration files it wrote, which the record does not list yet,
    are removed, and so is the output directory when this run made it and it is left empty. A
    run that failed later leaves its record without a manifest: incomplete, and --resume
    continues it."""
    try:
        yield
    except BaseException:
        if not record.written:
            for name in plan.calibrations:
                path = os.path.join(out_dir, name)
                if name in record.entries and name not in record.found and os.path.isfile(path):
                    os.remove(path)
            if created:
                with contextlib.suppress(OSError):
                    os.rmdir(out_dir)  # only when empty
        raise


def _render_frame(filt, errors, guard, frame, t, cameras, progress_note):
    """Updates the filter for time t; its output, one image per camera. An interrupt during the
    render (the filter aborted) raises Interrupted, without the filter's warning about it."""
    errors.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ok = filt.UpdateTimeStep(t) if t is not None else filt.Update()
    guard.check(progress_note())
    for w in caught:
        warnings.warn(w.message, w.category, stacklevel=3)
    errors.raise_if_any(f"frame {frame}" + ("" if t is None else f" (time {t:g})"))
    output = filt.GetOutputDataObject(0)
    if (ok == 0 and t is not None) or not isinstance(output, vtkMultiBlockDataSet) \
            or output.GetNumberOfBlocks() != cameras:
        raise VTKError(f"frame {frame}: vtkDICRasterFilter produced no images")
    return output


def _write_job(img, job, record, out_dir, fields, fmt, bit_depth, scale, full_scale, sensor):
    """Writes and records the files of one frame and camera that are not finished yet: the
    image, then the truth's u and v planes. With a sensor model the filter's output already is
    the file's grey levels (its ADC stage)."""
    if not isinstance(img, vtkImageData):
        raise VTKError(f"frame {fields['frame']}: no image for camera {fields['camera']}")
    file, *truth_files = job
    if not record.done(file):
        values = image_to_numpy(img, "intensity")
        grey = dn_to_grey(values, bit_depth) if sensor else \
            to_grey_levels(values, bit_depth, scale, full_scale)
        del values
        record.add(write_image(os.path.join(out_dir, file), grey, fmt), kind="image", **fields)
        del grey
    if truth_files:
        d = image_to_numpy(img, "displacement_px")
        for c, tfile in enumerate(truth_files):
            if not record.done(tfile):
                path = write_float_tiff(os.path.join(out_dir, tfile), d[..., c])
                record.add(path, kind="truth", component="uv"[c], **fields)


def check_time_steps(steps, what):
    """Raises ValueError unless the time steps are finite and distinct: frames are numbered by
    them, and a truncated Exodus file reads its missing times as 0."""
    bad = [t for t in steps if not math.isfinite(t)]
    repeated = sorted({t for t in steps if steps.count(t) > 1})
    if bad or repeated:
        detail = f"time {bad[0]}" if bad else \
            f"time {repeated[0]:g} appears {steps.count(repeated[0])} times"
        raise ValueError(f"{what}: the time steps are not distinct finite values ({len(steps)} "
                         f"steps, {detail}); is the file truncated or corrupt?")


class Plan:
    """What a sequence render was asked for, checked and set up (_plan): the filter, the jobs
    (frame, time, camera index) -> file names, the files in output order and the record's
    fingerprint. render_sequence runs it in this process, distribute.py over MPI ranks."""

    def __init__(self, **fields):
        self.__dict__.update(fields)


def _plan(source, cameras, time_steps, displacement, texture, subsampling, format, bit_depth,
          scale, name_pattern, truth, memory_budget, sensor, filter_options):
    cameras = _camera_list(cameras)
    fmt = FORMATS.get(str(format).lower())
    if fmt is None:
        raise ValueError(f"unknown image format {format!r} (tiff, png or bmp)")
    model = sm.as_sensor_model(sensor)
    if model is not None and model.bit_depth is not None:
        if bit_depth is not None and bit_depth != model.bit_depth:
            raise ValueError(f"bit depth {bit_depth} and the sensor's bit_depth "
                             f"{model.bit_depth} differ")
        bit_depth = model.bit_depth
    bit_depth = 8 if bit_depth is None else bit_depth
    check_bit_depth(bit_depth)
    if fmt == "bmp" and bit_depth != 8:
        raise ValueError("BMP files are 8-bit: use tiff or png for 16 bits")
    budget = None if memory_budget is None else _budget_bytes(memory_budget)
    names = camera_names(cameras)

    filt, errors, algorithm, data, full_scale, tex_img = _setup(
        source, cameras, displacement, texture, subsampling, truth, filter_options)
    lo_hi = grey_range(scale, full_scale)  # validates `scale` before any rendering
    sensor_values = None
    if model is not None:
        if model.dn_per_unit is not None and scale is not None:
            raise ValueError("give the sensor's dn_per_unit or scale, not both: with "
                             "dn_per_unit the sensor model maps intensities to grey levels")
        sensor_values = sm.resolve(model, bit_depth, lo_hi)
        sm.configure(filt, sensor_values)

    all_steps = time_steps_of(filt) if algorithm is not None else []
    errors.raise_if_any("reading the input")
    check_time_steps(all_steps, "the source")
    steps = list(all_steps) if time_steps is None else [float(t) for t in time_steps]
    if not steps:
        steps = [None]
    frames = frame_numbers(all_steps, steps)
    ext = EXTENSIONS[fmt]
    jobs = {}  # (frame, t, camera index) -> the job's file names: the image, then truth u, v
    used = {f"{n}.yaml" for n in names} | {mf.RECORD, mf.MANIFEST}
    for frame, t in zip(frames, steps):
        for index, name in enumerate(names):
            try:
                file = name_pattern.format(camera=name, index=index, frame=frame,
                                           time=0.0 if t is None else t, ext=ext)
            except (KeyError, IndexError, ValueError) as e:
                raise ValueError(f"bad name_pattern {name_pattern!r}: {e}") from None
            if os.path.basename(file) != file or file in (".", ".."):
                raise ValueError(f"name_pattern {name_pattern!r} gives {file!r}, not a file name")
            stem = os.path.splitext(file)[0]
            job = [file] + ([f"{stem}_u.tiff", f"{stem}_v.tiff"] if truth else [])
            for f in job:
                if f in used:
                    raise ValueError(f"name_pattern {name_pattern!r} gives {f} twice")
                used.add(f)
            jobs[(frame, t, index)] = job

    # Impossible sizes: refused before anything is written (and before the filter would refuse
    # the first frame's update, after the calibration files were written).
    # A scene the filter cannot convert is left to the render to report (as before) unless a
    # budget asks for the estimate.
    try:
        parts = _estimate(filt, errors, cameras, bit_depth, truth)
    except RuntimeError:
        if budget is not None:
            raise
        errors.clear()
        parts = None
    if budget is not None and parts["total"] > budget:
        raise MemoryBudgetError(memory.over_budget_message(parts, budget))
    available = memory.available()
    if parts is not None and available is not None and parts["total"] > available:
        raise InsufficientMemoryError(memory.insufficient_message(
            parts, available, cameras, truth, filt.GetSubSampling()))

    calibrations = [f"{n}.yaml" for n in names]
    outputs = calibrations + [f for job in jobs.values() for f in job]
    fingerprint = {
        "source": mf.source_description(algorithm, data), "time_steps": list(all_steps),
        "cameras": [{"name": n, **mf.camera_parameters(c)} for n, c in zip(names, cameras)],
        "texture": mf.texture_description(tex_img), "filter": mf.filter_settings(filt),
        "format": fmt, "bit_depth": bit_depth, "scale": list(lo_hi),
        "name_pattern": name_pattern, "truth": bool(truth)}
    if sensor_values is not None:  # absent without one, so that older records still resume
        fingerprint["sensor"] = mf.sensor_settings(filt)

    return Plan(filt=filt, errors=errors, cameras=cameras, names=names, jobs=jobs,
                outputs=outputs, calibrations=calibrations, fingerprint=fingerprint,
                frames=frames, steps=steps, all_steps=all_steps, fmt=fmt, bit_depth=bit_depth,
                scale=scale, lo_hi=lo_hi, full_scale=full_scale, sensor_values=sensor_values,
                name_pattern=name_pattern, truth=truth)


def manifest_scene(plan, displacement, run_info):
    """The manifest's scene (JSON values) of a finished plan."""
    fingerprint, names, cameras, filt = plan.fingerprint, plan.names, plan.cameras, plan.filt
    fmt, bit_depth, lo_hi = plan.fmt, plan.bit_depth, plan.lo_hi
    name_pattern, truth, all_steps = plan.name_pattern, plan.truth, plan.all_steps
    frames, steps = plan.frames, plan.steps
    return {
        "source": fingerprint["source"], "displacement": displacement,
        "time_steps": list(all_steps), "frames": frames, "times": steps,
        "cameras": [{"name": n, "calibration": f"{n}.yaml", **mf.camera_parameters(c)}
                    for n, c in zip(names, cameras)],
        "texture": fingerprint["texture"],
        "options": {"format": fmt, "bit_depth": bit_depth, "scale": list(lo_hi),
                    "name_pattern": name_pattern, "truth": bool(truth),
                    "subsampling": filt.GetSubSampling(),
                    "threads": filt.GetNumberOfThreads(),
                    "filter": fingerprint["filter"],
                    "sensor": fingerprint.get("sensor")},
        "run": run_info}


def render_sequence(source, cameras, out_dir, time_steps=None, displacement=None, texture=None,
                    subsampling=2, format="tiff", bit_depth=None, scale=None,
                    name_pattern="{camera}_{frame:04d}.{ext}", progress=True, resume=False,
                    truth=False, manifest=True, memory_budget=None, run_info=None, sensor=None,
                    distribute=False,
                    **filter_options):
    """Renders every time step x camera of `source` with vtkDICRasterFilter into image files.

    source       a VTK algorithm (a reader: its TIME_STEPS are rendered) or a mesh data object.
    cameras      vtkDICCamera or a sequence of them.
    out_dir      created if missing.
    time_steps   times to render; None = all of the source's TIME_STEPS (one image per camera
                 when it has none).
    displacement name of the 3-component point array of displacements (None = undeformed).
    texture      None, a vtkImageData, an algorithm producing one (vtkDICSpeckleSource) or an
                 image file path; given, the shading is SHADING_TEXTURE unless filter_options
                 says otherwise.
    format       "tiff", "png" or "bmp" (BMP is 8-bit only), written with VTK's writers.
    bit_depth    grey-level bits, 8 ... 16 (default: the sensor's bit_depth, else 8): 8-bit
                 files for 8, 16-bit files holding 0 ... 2**bit_depth - 1 (unshifted) above.
    scale        how intensities become grey levels: with M = 2**bit_depth - 1,
                     g = floor(clamp((I - lo) / (hi - lo), 0, 1) * M + 1/2)
                 where (lo, hi) = (0, full scale) for scale=None, (0, scale) for a number, or the
                 pair given. The full scale is the maximum of the texture's scalar type for an
                 integer texture (255 for 8-bit, 65535 for 16-bit) and 1.0 for a float texture or
                 nodal/analytic shading. So an 8-bit texture keeps its grey levels in an 8-bit
                 file and is multiplied by 65535/255 = 257 in a 16-bit one.
    name_pattern file name per image; fields camera (name), index (camera index), frame (frame
                 number, see frame_numbers), time, ext ("tiff", "png", "bmp").
    progress     a progress bar on stderr (tqdm when installed).
    resume       keep the files a previous run into `out_dir` finished: every file its record
                 (manifest.RECORD) lists with the size and sha256 it still has is not rendered
                 again; anything else is. Refused (ValueError) when the record was made with
                 other settings (cameras, mesh, texture, options, format, names).
    truth        also write the filter's displacement_px truth (project(x now) - project(x at
                 the reference) of the material point each pixel sees, pixels, NaN off the mesh)
                 as two 32-bit float TIFFs beside each image, <image stem>_u.tiff (along image
                 columns) and _v.tiff (along rows), row 0 = top.
    manifest     write manifest.json (manifest.MANIFEST) when every file is finished.
    memory_budget  bytes (or a size like "4G"): refuse (MemoryBudgetError) before writing
                 anything when estimate_memory exceeds it.
    run_info     JSON values added to the manifest's scene as "run" (the command line, ...).
    sensor       None (ideal images), or a camera sensor model: a dicraster.SensorModel or a
                 dict of its fields (psf_sigma_px, electrons_per_unit, input_full_scale,
                 full_well_electrons, shot_noise, read_noise_electrons, dn_per_unit,
                 black_level, bit_depth, seed; sensor.py), applied by the filter after the
                 resolve and quantised to the file's bit depth. Without dn_per_unit the grey
                 levels are those `scale` gives (plus black_level), with the noise; camera c of
                 frame f gets the seed sensorSeed(seed, f, c), so files are reproducible one by
                 one. Recorded in the record's fingerprint and the manifest.
    distribute   under MPI (mpirun -np N pvbatch|python3 script.py, every rank calling
                 render_sequence with the same arguments): the frame x camera jobs are handed
                 out to the ranks on request (dicraster.distribute), each rank writing its
                 files into out_dir; rank 0 keeps the record and writes the manifest. The files
                 are bit for bit those of a run in one process. Without MPI (a plain python3,
                 not started by mpirun) the same as distribute=False.
    filter_options  further vtkDICRasterFilter settings, e.g. threads=4, background=0.0,
                 shading="analytic", texture_interpolation="linear" (see apply_filter_option).

    Each camera's calibration is written beside the images as <camera>.yaml
    (vtkDICCamera.WriteOpenCVFile, cv::FileStorage layout). Every file is written under a
    temporary name and renamed when complete, then recorded (name, size, sha256) in the record;
    temporaries a killed run left are removed. The frames are rendered and written one at a
    time, so memory does not grow with their number. SIGINT (Ctrl-C) and SIGTERM stop the
    render at its next tile (progress.InterruptGuard), keep what is finished and raise
    progress.Interrupted (a KeyboardInterrupt). Returns the run's files: the calibration files,
    then per frame and camera the image (and its truth files), frame-major. Raises
    ValueError/TypeError for bad arguments and VTKError when VTK reports an error while reading
    or rendering.
    """
    def make_plan():
        plan = _plan(source, cameras, time_steps, displacement, texture, subsampling, format,
                     bit_depth, scale, name_pattern, truth, memory_budget, sensor,
                     filter_options)
        os.makedirs(out_dir, exist_ok=True)
        return plan

    out_dir = os.fspath(out_dir)
    created = not os.path.isdir(out_dir)
    if distribute:
        from . import distribute as dist
        controller = dist.controller()
        if controller is not None:  # under MPI, also on one rank (mpirun -np 1, pvbatch)
            return dist.render_distributed(make_plan, controller, out_dir, progress, resume,
                                           manifest, displacement, run_info)
    plan = make_plan()
    filt, errors, names, cameras = plan.filt, plan.errors, plan.names, plan.cameras
    jobs, outputs = plan.jobs, plan.outputs
    fingerprint, frames, steps = plan.fingerprint, plan.frames, plan.steps
    fmt, bit_depth, scale, full_scale = plan.fmt, plan.bit_depth, plan.scale, plan.full_scale
    sensor_values = plan.sensor_values
    with mf.OutputRecord(out_dir, fingerprint, resume) as record, InterruptGuard() as guard, \
            _no_calibrations_without_images(plan, record, out_dir, created):
        start_run(plan, record, out_dir)
        finished = sum(all(record.done(f) for f in job) for job in jobs.values())
        total, kept_jobs = len(jobs), finished

        def progress_note():
            if finished == 0:
                return f"none of the {total} images was finished"
            return (f"{finished} of {total} images finished (listed in {record.path}; resume "
                    "to render the rest)")

        observer = guard.watch(filt)
        try:
            with progress_bar(total, "rendering", enabled=progress) as bar:
                bar.update(finished)
                for frame, t in zip(frames, steps):
                    pending = [i for i in range(len(cameras))
                               if not all(record.done(f) for f in jobs[(frame, t, i)])]
                    if not pending:
                        continue
                    guard.check(progress_note())
                    output = _render_frame(filt, errors, guard, frame, t, len(cameras),
                                           progress_note)
                    for index in pending:
                        _write_job(output.GetBlock(index), jobs[(frame, t, index)], record,
                                   out_dir, dict(frame=frame, time=t, camera=names[index]),
                                   fmt, bit_depth, scale, full_scale, sensor_values)
                        finished += 1
                        bar.update(1)
                        guard.check(progress_note())
                    del output  # the filter's next update frees the frame's images
        finally:
            filt.RemoveObserver(observer)
            errors.close()
        if manifest:
            scene = manifest_scene(plan, displacement, run_info)
            mf.write_manifest(out_dir, outputs, scene, record.entries)
        kept = sorted(record.found & set(outputs))
    return RenderedFiles([os.path.join(out_dir, f) for f in outputs], kept,
                         os.path.join(out_dir, mf.MANIFEST) if manifest else None,
                         finished - kept_jobs)
