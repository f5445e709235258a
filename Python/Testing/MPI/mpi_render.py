"""The render the MPI tests run, as one process or under mpirun (every rank runs this script):
render_sequence(..., distribute=True) of the deforming block, 2 cameras, with truth and the
sensor model (so that the per-frame, per-camera noise seeds are exercised).

    mpi_render.py OUT [--frames N] [--resume] [--size WxH] [--surface [--pieces]]

--surface: the block's boundary surface (vtkDataSetSurfaceFilter) rather than the block;
--pieces: the data-parallel path, each rank holding a consecutive run of the surface's cells
(as ParaView's readers split a mesh over ranks), which dicraster.distribute.gathered_series
assembles on every rank before rendering."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import dicraster  # noqa: E402
from dicraster import distribute  # noqa: E402
from sequence_fixtures import DeformingBlock  # noqa: E402

SENSOR = dict(electrons_per_unit=40.0, shot_noise=True, read_noise_electrons=5.0, seed=7)


def surface(block, pieces):
    from vtkmodules.vtkFiltersCore import vtkExtractCells
    from vtkmodules.vtkFiltersGeometry import vtkDataSetSurfaceFilter

    boundary = vtkDataSetSurfaceFilter()
    boundary.SetInputConnection(block.GetOutputPort())
    boundary.PassThroughCellIdsOff()
    boundary.PassThroughPointIdsOff()
    ctrl = distribute.controller()
    if not pieces or ctrl is None:
        return boundary
    rank, ranks = ctrl.GetLocalProcessId(), ctrl.GetNumberOfProcesses()
    boundary.Update()
    cells = boundary.GetOutput().GetNumberOfCells()
    piece = vtkExtractCells()  # this rank's consecutive run of cells
    piece.SetInputConnection(boundary.GetOutputPort())
    piece.AddCellRange(cells * rank // ranks, cells * (rank + 1) // ranks - 1)
    return distribute.gathered_series(piece, ctrl)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--frames", type=int, default=3)
    p.add_argument("--size", default="96x72")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--surface", action="store_true")
    p.add_argument("--pieces", action="store_true")
    p.add_argument("--stats", help="rank 0 writes the distribution's timings here (JSON)")
    args = p.parse_args()
    w, h = map(int, args.size.split("x"))
    cams = dicraster.stereo_rig(300.0, 20.0, image_size=(w, h), focal_length_mm=50.0,
                                pixel_size_mm=0.03 * 160 / w, target=(10.0, 8.0, 0.0))
    speckle = dicraster.vtkDICSpeckleSource()
    speckle.SetSeed(3)
    source = DeformingBlock(args.frames)
    if args.surface:
        source = surface(source, args.pieces)
    source = dicraster.planar_texture_coordinates(source)
    files = dicraster.render_sequence(source, cams, args.out,
                                      displacement="disp", texture=speckle, truth=True,
                                      progress=False, subsampling=2, resume=args.resume,
                                      sensor=SENSOR, threads=args.threads, distribute=True)
    ctrl = distribute.controller()
    rank = ctrl.GetLocalProcessId() if ctrl is not None else 0
    if args.stats and rank == 0:
        with open(args.stats, "w") as f:
            json.dump(getattr(files, "distribution", None), f)
    print(f"rank {rank}: {files.rendered} jobs rendered")


if __name__ == "__main__":
    main()
