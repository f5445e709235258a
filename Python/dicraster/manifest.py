"""Bookkeeping of a sequence render's output directory: the record that makes a run resumable and
the manifest written when it completes.

record   <out>/dicraster-record.jsonl, JSON lines. The first holds the settings fingerprint (what
         the files depend on: cameras, filter settings, texture, mesh, format, names); each
         further line one finished file: {"file", "kind", "frame", "camera", "size", "sha256"},
         appended after the file was renamed into place, so a listed file was complete when it
         was listed. A run killed while appending leaves at most a torn last line, which is
         ignored. Resuming re-hashes every listed file and renders again whatever is missing,
         listed with another size or hash, or not listed at all. The ranks of a distributed
         run other than 0 each append to their own <out>/dicraster-record.rank<k>.jsonl
         (PART_RECORD); rank 0 merges them at the end, and a run resuming after a kill (on any
         number of ranks, or in one process) reads them too.
manifest <out>/manifest.json, written (under a temporary name, then renamed) only when every
         file of the run is finished and removed when a run starts, so its presence means the
         directory holds the complete set it lists: every file with size and sha256, the
         software versions and the scene's parameters.

The directory is locked (flock) while a run writes to it, so two runs cannot interleave.
"""
import datetime
import fcntl
import glob
import hashlib
import json
import os
import platform

RECORD = "dicraster-record.jsonl"
# A distributed run's ranks other than 0 each keep their own record (distribute.py), merged
# into RECORD by rank 0 at the end, or by the next run that resumes after a kill.
PART_RECORD = "dicraster-record.rank{rank}.jsonl"
MANIFEST = "manifest.json"
RECORD_VERSION = 1


def sha256_of(path, chunk=1 << 20):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(chunk), b""):
            h.update(block)
    return h.hexdigest()


def file_entry(path, **fields):
    """{"file": basename, "size", "sha256", **fields} of a finished file."""
    return {"file": os.path.basename(path), **fields, "size": os.path.getsize(path),
            "sha256": sha256_of(path)}


def atomic_write_text(path, text):
    """Writes `text` to `path` through a temporary name in the same directory and a rename, so
    `path` holds either its old content or all of the new."""
    from .images import temporary_name

    tmp = temporary_name(path)
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def software_versions():
    from vtkmodules.vtkCommonCore import vtkVersion

    versions = {"dicraster": dicraster_version(), "vtk": vtkVersion.GetVTKVersionFull(),
                "python": platform.python_version(), "platform": platform.platform()}
    try:
        import paraview
        versions["paraview"] = getattr(paraview, "__version__", None)
    except ImportError:
        versions["paraview"] = None
    try:
        import numpy
        versions["numpy"] = numpy.__version__
    except ImportError:
        pass
    return versions


def dicraster_version():
    try:
        from ._version import __version__
    except ImportError:  # the source tree, not a build or install
        return "unknown"
    return __version__


def camera_parameters(camera):
    """A vtkDICCamera's model as plain JSON values (OpenCV conventions, see README.md)."""
    return {"image_size": list(camera.GetImageSize()),
            "intrinsics_fx_fy_cx_cy_skew": list(camera.GetIntrinsics()),
            "distortion": list(camera.GetDistortionCoefficients()),
            "rotation": list(camera.GetRotation()),
            "translation": list(camera.GetTranslation())}


# The vtkDICRasterFilter settings the images depend on (NumberOfThreads does not): what a
# resumed run must match and what the manifest lists.
FILTER_SETTINGS = ("DisplacementArrayName", "Shading", "NodalArrayName",
                   "TextureCoordinatesArrayName", "TextureInterpolation", "AnalyticFunction",
                   "AnalyticParameters", "AnalyticDomain", "SubSampling", "MaximumGeometricError",
                   "BackgroundValue",
                   "CullBackFaces", "SkipUnsupportedCells", "OutputTruthArrays")


def filter_settings(filt):
    values = {}
    for name in FILTER_SETTINGS:
        value = getattr(filt, "Get" + name)()
        values[name] = list(value) if isinstance(value, tuple) else value
    return values


def sensor_settings(filt):
    """The filter's sensor model (its Sensor* properties) as JSON values, None when every stage
    is off; the seed is the base seed, camera c of frame f drawing with sensorSeed(seed, f, c)."""
    from .sensor import settings

    values = settings(filt)
    if values is not None:
        values["seeds"] = "sensorSeed(seed, frame, camera)"
    return values


def _hash_array(h, array):
    from vtkmodules.util import numpy_support

    if array is not None and array.GetNumberOfTuples() > 0:
        h.update(str(array.GetName()).encode())
        h.update(numpy_support.vtk_to_numpy(array).tobytes())


def dataset_digest(data):
    """sha256 of a mesh's points, cells and point data (a composite's leaves in order)."""
    from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet, vtkPolyData, \
        vtkUnstructuredGrid

    h = hashlib.sha256()
    leaves = []
    if isinstance(data, vtkCompositeDataSet):
        it = data.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            leaves.append(it.GetCurrentDataObject())
            it.GoToNextItem()
    else:
        leaves.append(data)
    for leaf in leaves:
        h.update(leaf.GetClassName().encode())
        if hasattr(leaf, "GetPoints") and leaf.GetPoints() is not None:
            _hash_array(h, leaf.GetPoints().GetData())
        if isinstance(leaf, vtkUnstructuredGrid) and leaf.GetCells() is not None:
            _hash_array(h, leaf.GetCells().GetConnectivityArray())
            _hash_array(h, leaf.GetCells().GetOffsetsArray())
            _hash_array(h, leaf.GetCellTypesArray())
        elif isinstance(leaf, vtkPolyData):
            for cells in (leaf.GetVerts(), leaf.GetLines(), leaf.GetPolys(), leaf.GetStrips()):
                _hash_array(h, cells.GetConnectivityArray())
                _hash_array(h, cells.GetOffsetsArray())
        pd = leaf.GetPointData() if hasattr(leaf, "GetPointData") else None
        for k in range(pd.GetNumberOfArrays() if pd is not None else 0):
            _hash_array(h, pd.GetArray(k))
    return h.hexdigest()


def _file_identity(path):
    path = os.path.abspath(os.fspath(path))
    try:
        st = os.stat(path)
    except OSError:
        return {"path": path}
    return {"path": path, "size": st.st_size, "mtime_ns": st.st_mtime_ns}


def source_description(algorithm, data):
    """What the images are of: the files the source pipeline reads (path, size, mtime) and its
    algorithms, or for a mesh data object the sha256 of its points, cells and point data."""
    if algorithm is None:
        return {"data": data.GetClassName(), "sha256": dataset_digest(data)}
    chain, files, seen = [], [], set()

    def walk(alg):
        if alg is None or id(alg) in seen:
            return
        seen.add(id(alg))
        chain.append(type(alg).__name__)
        names = [alg.GetFileName()] if hasattr(alg, "GetFileName") else []
        names += [path for _, path in getattr(alg, "entries", [])]  # readers.SeriesReader
        files.extend(_file_identity(n) for n in names if n)
        walk(getattr(alg, "reader", None))
        for port in range(alg.GetNumberOfInputPorts()):
            for c in range(alg.GetNumberOfInputConnections(port)):
                walk(alg.GetInputAlgorithm(port, c))

    walk(algorithm)
    return {"pipeline": chain, "files": files}


def texture_description(image):
    from vtkmodules.util import numpy_support

    if image is None:
        return None
    scalars = image.GetPointData().GetScalars()
    return {"dimensions": list(image.GetDimensions()),
            "scalar_type": image.GetScalarTypeAsString(),
            "components": scalars.GetNumberOfComponents(),
            "sha256": hashlib.sha256(numpy_support.vtk_to_numpy(scalars).tobytes()).hexdigest()}


class OutputRecord:
    """The record of one output directory (module docstring). Use as a context manager: it
    holds the directory's lock until closed."""

    def __init__(self, out_dir, fingerprint, resume, part=None):
        """part=None: the directory's record (locked; the parts of a distributed run are
        merged into it when resuming, removed otherwise). part=k: rank k's part record of a
        distributed run (PART_RECORD), which rank 0's lock covers; never resumed from."""
        self.out_dir = os.fspath(out_dir)
        self.path = os.path.join(self.out_dir, RECORD if part is None else
                                 PART_RECORD.format(rank=part))
        self.fingerprint = json.loads(json.dumps(fingerprint))  # as it reads back
        self.entries = {}   # file -> entry, finished files (verified when resumed)
        self.found = set()  # files a resumed run found finished
        self._fd = None
        self._lock = None
        if part is not None:
            return
        self._lock = os.open(self.out_dir, os.O_RDONLY)
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self._lock)
            raise ValueError(f"{self.out_dir}: another dicraster render is writing there") \
                from None
        try:
            parts = self.part_records()
            if resume:
                for path in [self.path] + parts:
                    self._load(path)
                self.found = set(self.entries)
                if parts and self.entries:
                    self.write_all()  # the parts' entries, before the parts go
            for path in parts:
                os.remove(path)
            for tmp in glob.glob(os.path.join(glob.escape(self.out_dir),
                                              "." + PART_RECORD.format(rank="*") + ".*.tmp")):
                os.remove(tmp)
        except BaseException:
            self.close()
            raise

    def part_records(self):
        pattern = os.path.join(glob.escape(self.out_dir), PART_RECORD.format(rank="*"))
        return sorted(glob.glob(pattern))

    def _load(self, path):
        if not os.path.isfile(path):
            return
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
        rows = []
        for line in lines:
            try:
                rows.append(json.loads(line))
            except ValueError:
                continue  # a torn last line of a killed run
        if not rows or rows[0].get("record") != RECORD_VERSION:
            raise ValueError(f"{path}: not a dicraster record; use another output "
                             "directory or render without resume")
        old = rows[0].get("fingerprint", {})
        if old != self.fingerprint:
            changed = sorted(k for k in set(old) | set(self.fingerprint)
                             if old.get(k) != self.fingerprint.get(k))
            raise ValueError(f"cannot resume in {self.out_dir}: it was rendered with other "
                             f"settings ({', '.join(changed)} differ); use another output "
                             "directory or render without resume")
        for entry in rows[1:]:
            name = entry.get("file")
            path = os.path.join(self.out_dir, str(name))
            if not isinstance(name, str) or os.path.basename(name) != name \
                    or not os.path.isfile(path) or os.path.getsize(path) != entry.get("size") \
                    or sha256_of(path) != entry.get("sha256"):
                continue
            self.entries[name] = entry

    def done(self, name):
        return name in self.entries

    @property
    def written(self):
        """Whether this run has written the record (it does so with its first finished image)."""
        return self._fd is not None

    def remove_stale_temporaries(self, names):
        """Temporary files of `names` (images.temporary_name) a killed run left behind."""
        for name in names:
            for tmp in glob.glob(os.path.join(glob.escape(self.out_dir),
                                              f".{glob.escape(name)}.*.tmp")):
                if tmp.rsplit(".", 2)[-2].isdigit():
                    os.remove(tmp)

    def add(self, path, write=True, **fields):
        """Records the finished file `path` (hashing it as it now is on disk); with write=False
        only in memory until the next add that writes (the calibration files: cheap to write
        again, and a run that fails before its first image should leave no record)."""
        entry = file_entry(path, **fields)
        self.entries[entry["file"]] = entry
        if not write:
            return entry
        if self._fd is None:
            self.write_all()
        else:
            os.write(self._fd, (json.dumps(entry, sort_keys=True) + "\n").encode())
        return entry

    def write_all(self):
        """(Re)writes the record: the fingerprint and every entry, then appended to. Started
        with what is finished so far: a run that fails before its first image leaves no
        record, a resumed one a record of verified files only."""
        if self._fd is not None:
            os.close(self._fd)
        header = {"record": RECORD_VERSION, "fingerprint": self.fingerprint}
        text = "".join(json.dumps(row, sort_keys=True) + "\n"
                       for row in [header, *self.entries.values()])
        atomic_write_text(self.path, text)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def merge(self, entries):
        """Adds entries another process recorded (a distributed run's ranks), appending them."""
        for entry in entries:
            self.entries[entry["file"]] = entry
        if self._fd is None:
            self.write_all()
            return
        os.write(self._fd, "".join(json.dumps(e, sort_keys=True) + "\n"
                                   for e in entries).encode())

    def close(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock is not None:
            os.close(self._lock)  # releases the flock
            self._lock = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def write_manifest(out_dir, files, scene, entries):
    """<out_dir>/manifest.json for the finished run: `files` (names, in order) with their
    record entries, the software versions and `scene` (JSON values)."""
    listed = [entries[name] for name in files]
    manifest = {
        "manifest_version": 1,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "software": software_versions(),
        "scene": scene,
        "calibration": [e for e in listed if e.get("kind") == "calibration"],
        "images": [e for e in listed if e.get("kind") == "image"],
        "truth": [e for e in listed if e.get("kind") == "truth"],
    }
    return atomic_write_text(os.path.join(out_dir, MANIFEST),
                             json.dumps(manifest, indent=1, sort_keys=False) + "\n")


def remove_manifest(out_dir):
    path = os.path.join(out_dir, MANIFEST)
    if os.path.exists(path):
        os.remove(path)
