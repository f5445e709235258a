"""A Monte Carlo study over MPI ranks: the bundled plate with a hole, rendered by a stereo rig
whose stereo angle, lens distortion and sensor noise seed vary, with every variant's frames x
cameras shared by the ranks (render_sequence(..., distribute=True)).

    . build/env.sh
    mpirun -np 4 pvbatch --symmetric Examples/MPI/sweep.py --out build/mpi-sweep
    mpirun -np 4 /usr/bin/python3 Examples/MPI/sweep.py --out build/mpi-sweep   # the same
    /usr/bin/python3 Examples/MPI/sweep.py --out build/mpi-sweep                # one process

(as root, and on a machine with fewer cores than ranks, add the options and variables of
dicraster.distribute.LOCAL_MPIRUN_OPTIONS / LOCAL_MPIRUN_ENVIRONMENT, e.g. --oversubscribe and
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1). pvbatch needs --symmetric: without
it only rank 0 runs the script and the others wait as ParaView servers. Every rank runs this
whole script with the same arguments; the files do not depend on the number of ranks. Rank 0
prints the summary and writes <out>/study.json mapping each file to its parameters (the same
thing `dicraster sweep SWEEP.json --mpi` does for a sweep described in a JSON file)."""
import argparse
import itertools
import json
import os

import dicraster
from dicraster import distribute, platehole


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--frames", type=int, default=4)
    p.add_argument("--size", default="640x480")
    args = p.parse_args()
    w, h = map(int, args.size.split("x"))
    ctrl = distribute.controller()
    rank = ctrl.GetLocalProcessId() if ctrl is not None else 0

    # Each rank builds the load history in memory (a file every rank reads would do as well;
    # vtkExodusIIWriter writes collectively under MPI, so one rank alone cannot write one).
    plate = platehole.PlateWithHole(frames=args.frames)
    speckle = dicraster.vtkDICSpeckleSource()
    speckle.SetDimensions(1024, 1024)
    speckle.SetSpeckleDiameter(6.0)
    study = []
    grid = itertools.product([15.0, 25.0], [None, (-0.1, 0.01, 0.0, 0.0)], [1, 2])
    for k, (angle, distortion, seed) in enumerate(grid):
        cameras = dicraster.stereo_rig(500.0, angle, image_size=(w, h), focal_length_mm=50.0,
                                       pixel_size_mm=0.00345 * 2464 / w, distortion=distortion)
        source = dicraster.planar_texture_coordinates(platehole.time_series(plate))
        out = os.path.join(args.out, f"variant_{k:02d}")
        files = dicraster.render_sequence(
            source, cameras, out, displacement=platehole.DISPLACEMENT, texture=speckle,
            subsampling=2, threads=1, progress=False, distribute=True,
            sensor=dict(electrons_per_unit=2000.0, shot_noise=True, read_noise_electrons=4.0,
                        seed=seed))
        study += [{"file": os.path.relpath(f, args.out), "stereo_angle_deg": angle,
                   "distortion": distortion, "noise_seed": seed} for f in files]
    if rank == 0:
        with open(os.path.join(args.out, "study.json"), "w") as f:
            json.dump(study, f, indent=1)
        ranks = ctrl.GetNumberOfProcesses() if ctrl is not None else 1
        print(f"{len(study)} files of 8 variants on {ranks} rank(s); {args.out}/study.json")


if __name__ == "__main__":
    main()
