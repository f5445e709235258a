"""Memory of a sequence render: the filter's eq.-37 estimate (vtkDICRasterFilter.EstimateMemory,
Core's dicraster::estimateMemory) plus what render_sequence itself holds while writing a frame,
the memory the machine has for it (Core's dicraster::availableMemory, through
vtkDICRasterFilter.GetAvailableMemory), and the byte sizes the command line takes and prints."""
import re

UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}


def parse_size(text):
    """Bytes from "4G", "512M", "1.5GiB", "123456" (binary units: K = 1024)."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([kmgt]?)(i?b)?\s*", str(text).lower())
    if m is None:
        raise ValueError(f"expected a size like 4G, 512M or 1000000, got {text!r}")
    value = float(m.group(1)) * UNITS[m.group(2)]
    if value < 1:
        raise ValueError(f"a memory size must be at least 1 byte, got {text!r}")
    return int(value)


def format_bytes(n):
    """1536 -> '1.5 KiB'; binary units, three significant figures."""
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1024
    return f"{n} B"


def writing_bytes(pixels, channels, bit_depth, truth):
    """What render_sequence holds beyond the filter's output while it writes one image: the
    intensities as a NumPy copy and to_grey_levels' one scratch array (8 bytes a value each),
    the grey levels and the writer's VTK copy of them (1 or 2 bytes each), and with truth the
    float32 u and v planes and their writer copies (16 bytes a pixel)."""
    grey = 1 if bit_depth == 8 else 2
    return pixels * (channels * (2 * 8 + 2 * grey) + (16 if truth else 0))


def estimate(filt, cameras, bit_depth=8, truth=False):
    """The memory estimate of rendering a sequence with `filt` (set up as render_sequence sets
    it up) frame by frame: a dict of bytes with geometry, frames, per_thread, threads (a count),
    writing (writing_bytes of the largest image) and total = geometry + frames + threads *
    per_thread + writing. A sequence streams to disk, so it is the same for any frame count.
    Raises RuntimeError when the filter cannot estimate (the filter's error says why)."""
    filter_total = filt.EstimateMemory()
    if filter_total < 0:
        raise RuntimeError("cannot estimate the memory (see the error above)")
    pixels = max(w * h for w, h in (c.GetImageSize() for c in cameras))
    frames = filt.GetEstimatedFramesMemory()
    # The filter's frames part is every camera's image of the frame and one more, the largest
    # of them len(cameras) + 1 times over: 8 bytes a channel plus, with truth, 36 bytes a pixel.
    per_pixel = frames // (len(cameras) + 1) // max(pixels, 1) \
        - (36 if filt.GetOutputTruthArrays() else 0)
    channels = max(per_pixel // 8, 1)
    parts = {"geometry": filt.GetEstimatedGeometryMemory(), "frames": frames,
             "per_thread": filt.GetEstimatedPerThreadMemory(),
             "threads": filt.GetEstimatedThreads(),
             "writing": writing_bytes(pixels, channels, bit_depth, truth)}
    parts["total"] = filter_total + parts["writing"]
    parts["channels"] = channels
    return parts


def describe(parts):
    """Lines for --dry-run: each part human-readable and in exact bytes."""
    def line(label, n):
        return f"  {label:<22} {format_bytes(n):>10}  ({n} bytes)"
    return [line("geometry", parts["geometry"]),
            line("frames (images held)", parts["frames"]),
            line(f"per thread (x {parts['threads']})", parts["per_thread"]),
            line("writing", parts["writing"]),
            line("total", parts["total"])]


def over_budget_message(parts, budget):
    return (f"the render needs about {format_bytes(parts['total'])} ({parts['total']} bytes: "
            f"geometry {parts['geometry']}, images {parts['frames']}, {parts['threads']} threads "
            f"x {parts['per_thread']}, writing {parts['writing']}) even streamed to disk frame "
            f"by frame, over the memory budget of {format_bytes(budget)} ({budget} bytes); "
            "fewer --threads, a lower --sub-sampling, smaller images or fewer cameras per run "
            "reduce it")


def available():
    """Bytes this machine can still give a render: /proc/meminfo's MemAvailable, lowered to the
    room under this process's cgroup memory limits (read by Core, the same figure the filter
    refuses an update against); None where it cannot be read."""
    from .DICRasterFilters import vtkDICRasterFilter

    n = vtkDICRasterFilter.GetAvailableMemory()
    return None if n < 0 else int(n)


def insufficient_message(parts, available_bytes, cameras, truth, subsampling):
    """The refusal of a render whose estimate `parts` (estimate()) exceeds `available_bytes`:
    the numbers, the largest camera and the settings that lower each part, largest first."""
    sizes = [tuple(c.GetImageSize()) for c in cameras]
    k = max(range(len(sizes)), key=lambda i: sizes[i][0] * sizes[i][1])
    name = cameras[k].GetName() if hasattr(cameras[k], "GetName") else f"cam{k}"
    total = parts["total"]
    workers = parts["threads"] * parts["per_thread"]

    def share(n):
        p = 100.0 * n / max(total, 1)
        return "<1 %" if p < 1 else f"{p:.0f} %"

    levers = sorted([
        (parts["frames"] + parts["writing"],
         f"the images take {format_bytes(parts['frames'] + parts['writing'])} "
         f"({share(parts['frames'] + parts['writing'])}, with writing them): a smaller "
         f"--image-size" + (", no --truth (36 + 16 bytes a pixel)" if truth else "")
         + " or fewer cameras per run"),
        (workers, f"the workers' tile buffers {format_bytes(workers)} ({parts['threads']} threads "
                  f"x {format_bytes(parts['per_thread'])}, {share(workers)}): fewer --threads "
                  f"or a lower --sub-sampling (now {subsampling})"),
        (parts["geometry"], f"the geometry {format_bytes(parts['geometry'])} "
                            f"({share(parts['geometry'])}): a smaller mesh"),
    ], key=lambda lever: -lever[0])
    return (f"camera '{name}' ({sizes[k][0]} x {sizes[k][1]} px, the largest of {len(cameras)}): "
            f"the render needs about {format_bytes(total)} of memory ({total} bytes) but only "
            f"{format_bytes(available_bytes)} ({available_bytes} bytes) is available on this "
            "machine; to fit, lower what takes the most: "
            + "; ".join(text for _, text in levers))
