"""MPI scale-out benchmark (Testing/Bench/README.md, `make bench-mpi`): the bundled plate
with a hole rendered with render_sequence(..., distribute=True) on 1, 2, 4, 8 ranks (mpirun with
dicraster.distribute.LOCAL_MPIRUN_OPTIONS), each configuration repeated.

A 2-core machine runs 4 and 8 ranks oversubscribed, so wall time says little about scaling.
Each rank measures instead where its time goes from entering render_sequence to leaving it:
busy (rendering and writing its jobs), waiting (for a job from the dispatcher; rank 0: for the
others' last jobs), serving (rank 0 answering requests), the end (rank 0: merging the records
and writing the manifest; all: the barrier behind it), and set-up (reading the mesh, planning,
the record: on every rank); distribute.LAST_TIMINGS has each rank's figures. The parallel
efficiency is E(N) = sum of busy / sum of rank time, the share of the ranks' time spent on the
jobs. Amdahl's law with a serial fraction s gives
E(N) = 1 / (1 + s (N - 1)); s is fitted (least squares on 1/E - 1 = s (N - 1) through the
per-N medians) and E(64) predicted. Busy CPU seconds (process time) are reported too: under
oversubscription a rank's busy wall time includes the time it waited for a core.

    . build/env.sh && /usr/bin/python3 Testing/Bench/bench_mpi.py [--ranks 1,2,4,8]
        [--repeats 3] [--frames 16] [--size 1280x960] [--out DIR] [--json FILE]
"""
import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def parse():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--ranks", default="1,2,4,8")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--frames", type=int, default=16)
    p.add_argument("--size", default="1280x960", help="image size WxH (default 1280x960)")
    p.add_argument("--subsampling", type=int, default=2)
    p.add_argument("--threads", type=int, default=1, help="render threads per rank")
    p.add_argument("--out", help="scratch directory (default: a temporary one)")
    p.add_argument("--json", help="write every run and the fit here")
    p.add_argument("--rank-run", nargs=2, metavar=("MESH", "RESULTS"), help=argparse.SUPPRESS)
    return p.parse_args()


def rank_run(args, mesh, results):
    """One rank of one run (under mpirun): renders, then writes its timings to RESULTS."""
    import dicraster
    from dicraster import distribute, platehole

    entered = time.perf_counter()  # after the imports: an interpreter's start is not the run's
    w, h = map(int, args.size.split("x"))
    cameras = dicraster.stereo_rig(500.0, 20.0, image_size=(w, h), focal_length_mm=50.0,
                                   pixel_size_mm=0.00345 * 2464 / w)
    speckle = dicraster.vtkDICSpeckleSource()
    speckle.SetDimensions(1024, 1024)
    speckle.SetSpeckleDiameter(6.0)
    speckle.SetSeed(5)
    source = dicraster.planar_texture_coordinates(dicraster.read_mesh(mesh))
    files = dicraster.render_sequence(source, cameras, os.path.join(results, "images"),
                                      displacement=platehole.DISPLACEMENT, texture=speckle,
                                      subsampling=args.subsampling, threads=args.threads,
                                      progress=False, distribute=True)
    ctrl = distribute.controller()
    rank = ctrl.GetLocalProcessId() if ctrl is not None else 0
    with open(os.path.join(results, f"rank{rank}.json"), "w") as f:
        json.dump({"total_s": time.perf_counter() - entered, **distribute.LAST_TIMINGS,
                   "wall_s": (getattr(files, "distribution", None) or {}).get("wall_s")}, f)


def one_run(args, mesh, ranks, scratch):
    """One run on `ranks` ranks; ranks=0: render_sequence in one process without mpirun (all
    cameras of a frame per update, no hand-out), the baseline of the 1-rank overhead."""
    from dicraster import distribute

    results = tempfile.mkdtemp(dir=scratch)
    command, env = [
        sys.executable, os.path.abspath(__file__), "--rank-run", mesh, results,
        "--frames", str(args.frames), "--size", args.size, "--subsampling",
        str(args.subsampling), "--threads", str(args.threads)], dict(os.environ)
    if ranks > 0:
        command, env = distribute.local_mpirun(ranks, command)
    start = time.perf_counter()
    r = subprocess.run(command, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if r.returncode != 0:
        sys.exit(f"bench_mpi: the {ranks}-rank run failed:\n{r.stderr[-3000:]}")
    rows = [json.load(open(os.path.join(results, f"rank{k}.json")))
            for k in range(max(ranks, 1))]
    shutil.rmtree(results)
    if ranks == 0:
        return {"ranks": 0, "render_wall_s": rows[0]["total_s"]}

    def total(key):
        return sum(r[key] for r in rows)

    busy = total("busy_s")
    return {"ranks": ranks, "mpirun_wall_s": wall, "render_wall_s": rows[0]["total_s"],
            "rank_time_s": total("total_s"), "busy_s": busy, "busy_cpu_s": total("busy_cpu_s"),
            "wait_s": total("wait_s"), "serve_s": rows[0]["serve_s"], "end_s": total("end_s"),
            # Reading the mesh, planning, the record: before the hand-out, on every rank.
            "setup_s": total("total_s") - total("work_s") - total("end_s"),
            "jobs": [r["jobs"] for r in rows], "efficiency": busy / total("total_s"),
            "per_rank": rows}


def amdahl(points):
    """Least-squares serial fraction s of 1/E - 1 = s (N - 1) over (N, E) points."""
    num = sum((1.0 / e - 1.0) * (n - 1) for n, e in points)
    den = sum((n - 1) ** 2 for n, _ in points)
    return num / den if den else 0.0


def main():
    args = parse()
    if args.rank_run:
        return rank_run(args, *args.rank_run)
    from dicraster import platehole

    scratch = args.out or tempfile.mkdtemp(prefix="bench-mpi-")
    os.makedirs(scratch, exist_ok=True)
    mesh = platehole.write_exodus(os.path.join(scratch, "plate.e"),
                                  platehole.PlateWithHole(frames=args.frames))
    runs = [one_run(args, mesh, 0, scratch) for _ in range(args.repeats)]
    counts = [int(n) for n in args.ranks.split(",")]
    for ranks in counts:
        for _ in range(args.repeats):
            runs.append(one_run(args, mesh, ranks, scratch))
            print(f"  {ranks} ranks: E = {runs[-1]['efficiency']:.3f}, jobs per rank "
                  f"{runs[-1]['jobs']}", file=sys.stderr)

    def med(rows, key):
        values = [r[key] for r in rows]
        m = statistics.median(values)
        return m, statistics.median(abs(v - m) for v in values)

    table, points = [], []
    for ranks in counts:
        rows = [r for r in runs if r["ranks"] == ranks]
        row = {"ranks": ranks, **{k: med(rows, k) for k in (
            "efficiency", "busy_s", "busy_cpu_s", "wait_s", "serve_s", "end_s", "setup_s",
            "rank_time_s", "render_wall_s")}}
        table.append(row)
        points.append((ranks, row["efficiency"][0]))
    s = amdahl(points)
    predicted = 1.0 / (1.0 + s * 63)
    print(f"\nplate with a hole, {args.frames} frames x 2 cameras, {args.size}, SS = "
          f"{args.subsampling}, {args.threads} thread(s) per rank, {args.repeats} runs each; "
          f"{platform.node()}, {os.cpu_count()} cores; median ± MAD\n")
    print("| ranks | efficiency E | busy s (sum) | busy CPU s (sum) | wait s (sum) | serve s "
          "(rank 0) | merge + barrier s (sum) | set-up s (sum) | rank time s (sum) | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in table:
        cells = " | ".join(f"{row[k][0]:.3f} ± {row[k][1]:.3f}" for k in (
            "efficiency", "busy_s", "busy_cpu_s", "wait_s", "serve_s", "end_s", "setup_s",
            "rank_time_s", "render_wall_s"))
        print(f"| {row['ranks']} | {cells} |")
    base = med([r for r in runs if r["ranks"] == 0], "render_wall_s")
    print(f"\nOne process without MPI (render_sequence, all cameras per update): "
          f"{base[0]:.3f} ± {base[1]:.3f} s")
    print(f"Amdahl fit: serial fraction s = {s:.4f}; predicted E(64) = {predicted:.3f} "
          f"(speed-up {64 * predicted:.1f})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"runs": runs, "serial_fraction": s, "predicted_efficiency_64": predicted,
                       "args": vars(args)}, f, indent=1)
    if not args.out:
        shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
