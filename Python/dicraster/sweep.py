"""`dicraster sweep SWEEP.json`: a parameter study (camera poses, lens distortion, sensor noise,
speckle seeds, ...) expanded into renders, run in one process or over MPI ranks (--mpi, under
mpirun), with a manifest that maps every output file to its parameters.

A sweep description is a JSON object (JSON rather than YAML: the package reads no YAML, and
JSON needs no further dependency):

    {"render": {"input": "plate.e", "displacement": "disp", "speckle": "4px",
                "image-size": "640x480", "frames": "0-9", "threads": 1},
     "sweep":  {"stereo-angle": [15, 20, 25], "distortion": ["0,0,0,0", "-0.1,0.01,0,0"],
                "read-noise": [0, 5], "speckle-seed": [1, 2, 3]},
     "out": "study/"}

"render" holds `dicraster render` options (long names without the dashes; true for a flag)
shared by every variant; "sweep" holds, per option, the values to try. The variants are the
Cartesian product of the "sweep" lists, in the order the options are given (the last one
varying fastest), variant k rendered by `dicraster render` into <out>/variant_<k:04d>/ with its
values added to the shared options; each variant's frames x cameras are its jobs. With --mpi
the ranks share every variant's jobs (render_sequence(distribute=True), variant after
variant). <out>/sweep-manifest.json, written when every variant is finished, lists the
variants with their parameters and every file (path relative to <out>, sha256, size, kind,
frame, camera) with its variant's parameters. --resume continues a killed sweep: each
variant resumes from its own record. Relative paths (input, texture, camera files, out) are
relative to the current directory.
"""
import itertools
import json
import os

from . import manifest as mf

SWEEP_MANIFEST = "sweep-manifest.json"


def load(path):
    """The sweep description in `path`, checked; ValueError names what is wrong."""
    try:
        with open(path, encoding="utf-8") as f:
            spec = json.load(f)
    except OSError as e:
        raise ValueError(f"cannot read the sweep description {path}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not JSON: {e}") from None
    if not isinstance(spec, dict) or not isinstance(spec.get("render", {}), dict) \
            or not isinstance(spec.get("sweep", {}), dict):
        raise ValueError(f"{path}: needs an object with \"render\" and \"sweep\" objects")
    unknown = sorted(set(spec) - {"render", "sweep", "out"})
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {', '.join(unknown)} (render, sweep, out)")
    for option, values in spec.get("sweep", {}).items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"{path}: sweep option {option!r} needs a non-empty list of values")
    for option in ("out", "resume", "mpi", "dry-run"):
        if option in spec.get("render", {}) or option in spec.get("sweep", {}):
            raise ValueError(f"{path}: {option!r} is the sweep's own, not a render option")
    return spec


def variants(spec):
    """[(directory name, {option: value})] of the Cartesian product of spec["sweep"]."""
    options = list(spec.get("sweep", {}))
    product = itertools.product(*(spec["sweep"][o] for o in options))
    return [(f"variant_{k:04d}", dict(zip(options, values))) for k, values in enumerate(product)]


def _argument(option, value):
    flag = "--" + option
    if value is True:
        return [flag]
    if value is False or value is None:
        return []
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    return [f"{flag}={value}"]  # one word: a value such as -0.2,0.05,0,0 is not an option


def render_arguments(spec, parameters, out_dir, mpi, resume, quiet):
    """The `dicraster render` argument list of one variant."""
    args = ["render"]
    for option, value in {**spec.get("render", {}), **parameters}.items():
        args += _argument(option, value)
    args += ["--out", out_dir] + (["--mpi"] if mpi else []) + (["--resume"] if resume else [])
    return args + (["--quiet"] if quiet else [])


def _rank():
    from .distribute import controller

    ctrl = controller()
    return ctrl.GetLocalProcessId() if ctrl is not None else 0


def run(spec, out_dir, mpi=False, resume=False, quiet=False):
    """Renders every variant (module docstring) and writes the sweep manifest; returns its
    path. Raises like `dicraster render` (cli.CLIError, ValueError, ...)."""
    from .cli import build_parser, run_render

    parser = build_parser()
    table = variants(spec)
    os.makedirs(out_dir, exist_ok=True)
    if _rank() == 0:
        path = os.path.join(out_dir, SWEEP_MANIFEST)
        if os.path.exists(path):
            os.remove(path)  # present only while it describes a finished sweep
    for name, parameters in table:
        argv = render_arguments(spec, parameters, os.path.join(out_dir, name), mpi, resume,
                                quiet)
        run_render(parser.parse_args(argv))
    if _rank() != 0:
        return None
    return write_manifest(spec, table, out_dir)


def write_manifest(spec, table, out_dir):
    """<out>/sweep-manifest.json from the variants' own manifests."""
    files, listed = [], []
    for name, parameters in table:
        with open(os.path.join(out_dir, name, mf.MANIFEST), encoding="utf-8") as f:
            variant = json.load(f)
        listed.append({"directory": name, "parameters": parameters})
        for kind in ("calibration", "images", "truth"):
            for entry in variant[kind]:
                files.append({**entry, "file": f"{name}/{entry['file']}", "variant": name,
                              "parameters": parameters})
    manifest = {"sweep_manifest_version": 1, "software": mf.software_versions(),
                "sweep": spec, "variants": listed, "files": files}
    return mf.atomic_write_text(os.path.join(out_dir, SWEEP_MANIFEST),
                                json.dumps(manifest, indent=1) + "\n")
