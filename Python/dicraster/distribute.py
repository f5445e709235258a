"""A sequence render over MPI ranks through VTK's vtkMPIController (render_sequence(...,
distribute=True), `dicraster render --mpi`, `mpirun -np N pvbatch script.py`).

Every rank runs the same script and calls render_sequence with the same arguments; each plans
the same jobs, frame-major. Rank 0 opens the output directory
(its lock, the record, a resume's checks), writes the calibration files and tells the others
what is left to do. Then the jobs are handed out on request: a rank > 0 sends rank 0 a request
(TAG_REQUEST: its rank and the job it finished) and receives the next job index (TAG_JOB; -1
when none is left), asking for its next job before it renders the current one, so that the
answer is there when it is done. Rank 0 renders jobs too and answers requests between its own
jobs and at each of its filter's progress events (one per finished tile); a frame that costs
more only keeps its own rank busy longer, which is why this stays balanced where a static split
would not (each rank holds at most one job in reserve). A job is one camera c of frame f,
rendered with vtkDICRasterFilter.ActiveCamera = c, or, when there are at least FRAMES_PER_RANK
frames per rank, one frame's cameras together (work_units). Each rank renders with its own
oneTBB threads, writes the files under temporary names and renames them (images.write_image)
and appends them to its own part record (manifest.PART_RECORD), so that a killed run can be
resumed on any number of ranks. At the end
each rank sends rank 0 its record entries and timings (TAG_DONE), rank 0 merges them into the
one record and writes manifest.json, and a barrier lets every rank return after it.

The images do not depend on which rank renders them (noise seeds are sensorSeed(seed, frame,
camera)), so the files and the manifest's file list and hashes are those of a run in one
process. A rank that fails while rendering (VTK error, full disk, SIGINT/SIGTERM) cannot leave
the others waiting: it aborts the whole MPI job (abort()), whose finished files stay listed;
so does one whose plan fails (an argument or a mesh the others do not see as bad).

With /usr/bin/python3 under mpirun, controller() initialises MPI through libmpi (ctypes) and
makes a vtkMPIController the global one: VTK's wrapped Initialize() expects MPI initialised, and
VTK's controller does all the rest, so mpi4py is not needed.

Data-parallel input (a mesh split over the ranks, as ParaView's readers give under pvbatch) is
gathered: gathered_series() assembles every rank's piece (gather_surface) at every time step on
every rank, so each renders the whole surface and the images are those of the whole mesh. A
depth composite of per-rank images is not built: at SubSampling > 1 compositing the resolved
pixels is not exact (it would need the sub-sample buffers), and a surface that needs it is far
beyond what these renders use; see README.md ("MPI") for the size criterion.
"""
import ctypes
import ctypes.util
import json
import os
import sys
import time
import traceback

from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP

TAG_REQUEST, TAG_JOB, TAG_DONE, TAG_PLAN = 8101, 8102, 8103, 8104
POLL_S = 0.02  # rank 0 looks for requests at most this often while it renders
FRAMES_PER_RANK = 4  # whole frames are handed out from this many frames per rank (work_units)
# This rank's timings of its last distributed render (seconds): setup_s (the record, the plan's
# hand-out), busy_s and busy_cpu_s (rendering and writing: wall and CPU), wait_s (waiting for a
# job; rank 0: for the others' last jobs), serve_s (rank 0 answering requests), work_s (all of
# the hand-out), end_s (merge and barrier). For benchmarks (Testing/Bench/bench_mpi.py).
LAST_TIMINGS = {}
_OWN = {}  # the controller this module made (python3 under mpirun), kept for its Finalize


# mpirun options for a run on this one machine, robust in CI containers: as many ranks as
# asked whatever the core count (--oversubscribe, no binding: bound ranks would share the cores
# they were dealt), started without ssh (plm isolated), talking through shared memory only (no
# network probing: btl self,vader, pml ob1, which also keeps UCX out), and no cross-memory
# attach, which a container without ptrace rights refuses. Open MPI refuses root without the
# two OMPI_ALLOW_RUN_AS_ROOT variables. A cluster run uses its own mpirun options instead.
LOCAL_MPIRUN_OPTIONS = ["--oversubscribe", "--bind-to", "none", "--mca", "plm", "isolated",
                        "--mca", "btl", "self,vader", "--mca", "pml", "ob1",
                        "--mca", "btl_vader_single_copy_mechanism", "none"]
LOCAL_MPIRUN_ENVIRONMENT = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
                            "OMPI_MCA_rmaps_base_oversubscribe": "1"}


def local_mpirun(ranks, command):
    """(argv, environment) that run `command` (a list) on `ranks` ranks on this machine with
    mpirun (LOCAL_MPIRUN_OPTIONS); None when mpirun is not installed."""
    import shutil

    mpirun = shutil.which("mpirun")
    if mpirun is None:
        return None
    env = dict(os.environ, **LOCAL_MPIRUN_ENVIRONMENT)
    return [mpirun, "-np", str(int(ranks)), *LOCAL_MPIRUN_OPTIONS, *command], env


def _mpi_library():
    """Open MPI's libmpi, the one ParaView's vtkParallelMPI links to."""
    for name in ("libmpi.so.40", ctypes.util.find_library("mpi")):
        if name:
            try:
                return ctypes.CDLL(name, mode=ctypes.RTLD_GLOBAL)
            except OSError:
                continue
    return None


def _under_mpirun():
    return any(k in os.environ for k in ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"))


def controller():
    """The MPI controller of this job: the global one where it is a vtkMPIController (pvbatch
    under mpirun), else one made here when the interpreter was started by mpirun (python3: MPI
    is initialised through libmpi, since VTK's wrapped Initialize() expects that done), else
    None (one process)."""
    try:
        from vtkmodules.vtkParallelCore import vtkMultiProcessController
        from vtkmodules.vtkParallelMPI import vtkMPIController
    except ImportError:
        return None
    ctrl = vtkMultiProcessController.GetGlobalController()
    if isinstance(ctrl, vtkMPIController):
        _check_symmetric(ctrl)
        return ctrl
    if "controller" in _OWN:
        return _OWN["controller"]
    if not _under_mpirun():
        return None
    lib = _mpi_library()
    if lib is None:
        raise RuntimeError("started by mpirun, but libmpi cannot be loaded")
    done = ctypes.c_int(0)
    lib.MPI_Initialized(ctypes.byref(done))
    if not done.value and lib.MPI_Init(None, None) != 0:
        raise RuntimeError("MPI_Init failed")
    ctrl = vtkMPIController()
    ctrl.Initialize()  # MPI already initialised (above)
    vtkMultiProcessController.SetGlobalController(ctrl)
    _OWN["controller"] = ctrl
    import atexit
    atexit.register(ctrl.Finalize)
    return ctrl


def _check_symmetric(ctrl):
    """pvbatch without --symmetric runs the script on rank 0 only, the other ranks serving
    ParaView's proxies: a hand-out would wait for them forever, so refuse it, ending the MPI
    job (Debian's pvbatch 5.11 does not end one on 2 ranks without --symmetric even after a
    script that does nothing)."""
    try:
        from paraview.modules.vtkRemotingCore import vtkProcessModule
    except ImportError:
        return
    pm = vtkProcessModule.GetProcessModule()
    if pm is not None and ctrl.GetNumberOfProcesses() > 1 and not pm.GetSymmetricMPIMode():
        print("dicraster: error: pvbatch runs this script on rank 0 only: start it with "
              "`pvbatch --symmetric` to distribute the render over the ranks", file=sys.stderr)
        abort(1)


def abort(code=1):
    """Ends the whole MPI job: after a rank's failure the others would wait for it forever.
    MPI_Abort where libmpi is at hand, else this process's exit, which mpirun answers by
    killing the other ranks."""
    sys.stderr.flush()
    lib = _mpi_library()
    try:
        world = ctypes.c_void_p.in_dll(lib, "ompi_mpi_comm_world") if lib else None
    except ValueError:
        world = None
    if world is not None:
        lib.MPI_Abort(ctypes.byref(world), code)
    os._exit(code)


def send_json(ctrl, value, dest, tag):
    from vtkmodules.vtkCommonCore import vtkCharArray
    from vtkmodules.util import numpy_support
    import numpy

    data = numpy.frombuffer(json.dumps(value).encode(), dtype=numpy.int8)
    array = numpy_support.numpy_to_vtk(data, deep=1, array_type=vtkCharArray().GetDataType())
    ctrl.Send(array, dest, tag)


def receive_json(ctrl, source, tag):
    from vtkmodules.vtkCommonCore import vtkCharArray
    from vtkmodules.util import numpy_support

    array = vtkCharArray()
    if not ctrl.Receive(array, source, tag):
        raise RuntimeError(f"MPI receive from rank {source} (tag {tag}) failed")
    return json.loads(numpy_support.vtk_to_numpy(array).tobytes().decode())


def _ints(*values):
    from vtkmodules.vtkCommonCore import vtkIntArray

    array = vtkIntArray()
    array.SetNumberOfTuples(len(values))
    for i, v in enumerate(values):
        array.SetValue(i, v)
    return array


class Dispatcher:
    """Rank 0's side of the job hand-out: its own next job, and answers to the other ranks'
    requests (serve(), polled with Iprobe so that rank 0 can render in between)."""

    def __init__(self, ctrl, pending, on_finished):
        self.ctrl, self.queue, self.on_finished = ctrl, list(pending), on_finished
        self.next = 0
        self.working = ctrl.GetNumberOfProcesses() - 1  # ranks not yet told to stop
        self.serve_s = 0.0
        self.polled = 0.0

    def poll(self):
        """serve() from a progress event, at most every POLL_S: each Iprobe also gives up the
        core (Open MPI yields when oversubscribed), which would slow rank 0's own render."""
        now = time.perf_counter()
        if now - self.polled >= POLL_S:
            self.polled = now
            self.serve()

    def take(self):
        if self.next >= len(self.queue):
            return None
        self.next += 1
        return self.queue[self.next - 1]

    def serve(self):
        from vtkmodules.vtkParallelCore import vtkMultiProcessController

        start = time.perf_counter()
        comm = self.ctrl.GetCommunicator()
        flag, source = [0], [0]
        while self.working > 0:
            comm.Iprobe(vtkMultiProcessController.ANY_SOURCE, TAG_REQUEST, flag, source)
            if not flag[0]:
                break
            request = _ints(0, 0)
            self.ctrl.Receive(request, source[0], TAG_REQUEST)
            if request.GetValue(1) >= 0:
                self.on_finished(request.GetValue(1))
            job = self.take()
            self.ctrl.Send(_ints(-1 if job is None else job), source[0], TAG_JOB)
            if job is None:
                self.working -= 1
        self.serve_s += time.perf_counter() - start

    def drain(self):
        """Answers requests until every other rank has been told to stop."""
        while self.working > 0:
            self.serve()
            time.sleep(0.001)  # Iprobe, not a blocking receive: Open MPI's spins on a core


def _worker_jobs(ctrl):
    """A rank > 0's jobs. The request for the next job goes out before the current one is
    rendered (a small message: Open MPI sends it eagerly, without waiting for rank 0), so the
    reply is usually there when the job is done, even when rank 0 was slow to answer because
    it was rendering or, oversubscribed, had no core. Yields (job index, seconds waited for
    it); a request reports the job finished before it (-1: none), for rank 0's progress."""
    rank = ctrl.GetLocalProcessId()
    ctrl.Send(_ints(rank, -1), 0, TAG_REQUEST)
    previous = -1
    while True:
        start = time.perf_counter()
        reply = _ints(0)
        ctrl.Receive(reply, 0, TAG_JOB)
        job = reply.GetValue(0)
        if job < 0:
            return
        ctrl.Send(_ints(rank, previous), 0, TAG_REQUEST)
        yield job, time.perf_counter() - start
        previous = job


def render_distributed(make_plan, ctrl, out_dir, progress, resume, manifest, displacement,
                       run_info):
    """render_sequence's distributed run (module docstring); every rank returns its
    RenderedFiles, rank 0's with `distribution`: the ranks' job counts and timings. A rank
    whose plan fails (bad arguments, an unreadable mesh) aborts the MPI job when there are
    other ranks, since they could otherwise wait for it forever; with one rank it raises."""
    from . import manifest as mf
    from .render import RenderedFiles, start_run

    rank, ranks = ctrl.GetLocalProcessId(), ctrl.GetNumberOfProcesses()
    try:
        plan = make_plan()
    except Exception as e:
        if ranks == 1:
            raise
        message = " ".join(str(e).split()) or type(e).__name__
        print(f"dicraster: error: {message} (rank {rank} of {ranks}; aborting the MPI job)",
              file=sys.stderr)
        abort(1)
    keys = list(plan.jobs)  # frame-major, as render_sequence renders them
    start = time.perf_counter()
    record, status = None, {}
    if rank == 0:
        try:
            record = mf.OutputRecord(out_dir, plan.fingerprint, resume)
            start_run(plan, record, out_dir)
            pending = [i for i, key in enumerate(keys)
                       if not all(record.done(f) for f in plan.jobs[key])]
            status = {"units": work_units(keys, pending, ranks), "found": sorted(record.found)}
        except (ValueError, OSError) as e:  # refused resume, locked directory, ...
            if record is not None:
                record.close()
            status = {"error": f"{type(e).__name__}: {e}"}
        for r in range(1, ranks):
            send_json(ctrl, status, r, TAG_PLAN)
    else:
        status = receive_json(ctrl, 0, TAG_PLAN)
    if "error" in status:
        kind, _, message = status["error"].partition(": ")
        raise (OSError if kind != "ValueError" else ValueError)(message)
    try:
        stats = _work(plan, ctrl, record, out_dir, keys, status["units"], progress)
        stats["setup_s"] = stats.pop("started") - start
        distribution = _finish(plan, ctrl, record, out_dir, stats, manifest, displacement,
                               run_info)
        if distribution is not None:
            distribution["wall_s"] = time.perf_counter() - start
    except BaseException:
        traceback.print_exc()
        print(f"dicraster: rank {rank} of {ranks} failed; aborting the MPI job (resume to "
              "finish it)", file=sys.stderr)
        abort(1)
    finally:
        if record is not None:
            record.close()
    files = RenderedFiles([os.path.join(out_dir, f) for f in plan.outputs],
                          sorted(set(status["found"]) & set(plan.outputs)),
                          os.path.join(out_dir, mf.MANIFEST) if manifest else None,
                          stats["jobs"])
    files.distribution = distribution
    return files


def work_units(keys, pending, ranks):
    """The pending jobs (indices into `keys`, frame-major) grouped into what is handed out:
    one frame's pending cameras together when there are at least FRAMES_PER_RANK such frames
    per rank (the filter then prepares the frame's scene once for all of them, where a job per
    camera would prepare it once per camera), else one job per frame and camera, so that a
    few frames still spread over many ranks. Either way the files are the same."""
    frames = {}
    for job in pending:
        frames.setdefault(keys[job][0], []).append(job)
    if len(frames) >= FRAMES_PER_RANK * ranks:
        return list(frames.values())
    return [[job] for job in pending]


def _work(plan, ctrl, record, out_dir, keys, units, progress):
    """This rank's share of the jobs; its timings: busy_s (rendering and writing), wait_s
    (waiting for a job: the request's round trip), serve_s (rank 0 answering requests)."""
    from . import manifest as mf
    from .progress import InterruptGuard, progress_bar
    from .render import _render_frame, _write_job

    rank = ctrl.GetLocalProcessId()
    stats = {"rank": rank, "jobs": 0, "busy_s": 0.0, "busy_cpu_s": 0.0, "wait_s": 0.0,
             "serve_s": 0.0, "started": time.perf_counter()}
    own = record if rank == 0 else mf.OutputRecord(out_dir, plan.fingerprint, False, part=rank)
    filt, errors = plan.filt, plan.errors
    try:
        with InterruptGuard() as guard, \
                progress_bar(len(units), "rendering", enabled=progress and rank == 0) as bar:
            note = lambda: f"resume in {out_dir} to render the rest"  # noqa: E731
            observers = [guard.watch(filt)]
            if rank == 0:
                dispatcher = Dispatcher(ctrl, range(len(units)), lambda unit: bar.update(1))
                observers.append(filt.AddObserver("ProgressEvent",
                                                  lambda *_: dispatcher.poll()))
                jobs = iter(lambda: dispatcher.take(), None)
            else:
                jobs = _worker_jobs(ctrl)
            served = lambda: dispatcher.serve_s if rank == 0 else 0.0  # noqa: E731
            for item in jobs:
                job, waited = item if rank > 0 else (item, 0.0)
                stats["wait_s"] += waited
                begin, serving, cpu = time.perf_counter(), served(), time.process_time()
                unit = [keys[k] for k in units[job]]
                frame, t = unit[0][:2]
                filt.SetActiveCamera(unit[0][2] if len(unit) == 1 else -1)
                output = _render_frame(filt, errors, guard, frame, t, len(plan.cameras), note)
                for key in unit:
                    index = key[2]
                    _write_job(output.GetBlock(index), plan.jobs[key], own, out_dir,
                               dict(frame=frame, time=t, camera=plan.names[index]), plan.fmt,
                               plan.bit_depth, plan.scale, plan.full_scale, plan.sensor_values)
                del output
                stats["jobs"] += len(unit)
                # Rank 0's answers to requests during its render count as serving, not busy.
                stats["busy_s"] += time.perf_counter() - begin - (served() - serving)
                stats["busy_cpu_s"] += time.process_time() - cpu
                if rank == 0:
                    bar.update(1)
                    dispatcher.serve()
                guard.check(note())
            if rank == 0:
                stats["serve_s"] = served()
                idle = time.perf_counter()
                dispatcher.drain()  # idle: the other ranks are finishing their last jobs
                stats["wait_s"] += time.perf_counter() - idle
            for observer in observers:
                filt.RemoveObserver(observer)
    finally:
        stats["work_s"] = time.perf_counter() - stats["started"]
        filt.SetActiveCamera(-1)
        errors.close()
        if own is not record:
            stats["entries"] = list(own.entries.values())
            own.close()
    return stats


def _finish(plan, ctrl, record, out_dir, stats, manifest, displacement, run_info):
    """The ranks' entries and timings to rank 0, which merges the records and writes the
    manifest; every rank leaves after it (a barrier). Returns rank 0's summary, else None."""
    from . import manifest as mf
    from .render import manifest_scene

    rank, ranks = ctrl.GetLocalProcessId(), ctrl.GetNumberOfProcesses()
    begin = time.perf_counter()
    summary = None
    if rank > 0:
        send_json(ctrl, stats, 0, TAG_DONE)
    else:
        per_rank = [stats]
        for r in range(1, ranks):
            other = receive_json(ctrl, r, TAG_DONE)
            record.merge(other.pop("entries"))
            per_rank.append(other)
        for path in record.part_records():
            os.remove(path)  # merged: the main record now lists every file
        if manifest:
            mf.write_manifest(out_dir, plan.outputs, manifest_scene(plan, displacement, run_info),
                              record.entries)
        stats["merge_s"] = time.perf_counter() - begin
        summary = {"ranks": ranks, "per_rank": per_rank}
    ctrl.Barrier()
    stats.setdefault("merge_s", time.perf_counter() - begin)
    stats["end_s"] = time.perf_counter() - begin
    LAST_TIMINGS.clear()
    LAST_TIMINGS.update({k: v for k, v in stats.items() if k != "entries"})
    return summary


def gather_surface(data, ctrl=None):
    """Every rank's piece of a distributed surface (vtkPolyData or a vtkUnstructuredGrid of
    surface cells), appended in rank order into one vtkUnstructuredGrid on every rank
    (vtkMultiProcessController.AllGather of the data objects, then vtkAppendFilter). When the
    ranks hold consecutive runs of the whole mesh's cells, as ParaView's readers split them,
    the cells come back in the whole mesh's order, so the images are those of the whole mesh.
    A volume mesh's pieces must be reduced to their boundary first with ghost cells (ParaView's
    Extract Surface), or the faces between pieces would be rendered as surface. With one
    process a copy of the data."""
    from vtkmodules.vtkFiltersCore import vtkAppendFilter

    ctrl = ctrl or controller()
    pieces = [data]
    if ctrl is not None and ctrl.GetNumberOfProcesses() > 1:
        pieces = []
        if not ctrl.AllGather(data, pieces):
            raise RuntimeError("gathering the surface pieces over the MPI ranks failed")
    append = vtkAppendFilter()
    append.MergePointsOn()  # points shared across pieces are one node again, as in the mesh
    append.SetTolerance(0.0)
    for piece in pieces:
        if piece is not None and piece.GetNumberOfCells() > 0:
            append.AddInputData(piece)
    if append.GetNumberOfInputConnections(0) == 0:
        raise ValueError("no rank holds any cell of the surface")
    append.Update()
    merged = append.GetOutput().NewInstance()
    merged.DeepCopy(append.GetOutput())
    return merged


def gathered_series(piece, ctrl=None):
    """A source of the whole surface at every time step of `piece` (this rank's algorithm
    giving its piece, e.g. a reader in ParaView's data-parallel mode): gather_surface at each
    of the piece's TIME_STEPS, collectively and up front, since the ranks then render different
    frames at different times. It holds every step's gathered surface (the memory criterion in
    README.md, "MPI"); render_sequence(gathered_series(piece), ..., distribute=True) renders
    it. Every rank must call it."""
    piece.UpdateInformation()
    info = piece.GetOutputInformation(0)
    steps = list(info.Get(SDDP.TIME_STEPS()) or []) if info.Has(SDDP.TIME_STEPS()) else []
    surfaces = []
    for t in steps or [None]:
        piece.UpdateTimeStep(t) if t is not None else piece.Update()
        surfaces.append(gather_surface(piece.GetOutputDataObject(0), ctrl))
    return GatheredSeries(steps, surfaces, piece)


class GatheredSeries(VTKPythonAlgorithmBase):
    """gathered_series' source: the gathered surfaces, one per time step."""

    def __init__(self, steps, surfaces, piece):
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkUnstructuredGrid")
        self.steps, self.surfaces = steps, surfaces
        self.reader = piece  # what manifest.source_description names as the input

    def RequestInformation(self, request, inInfo, outInfo):
        if self.steps:
            info = outInfo.GetInformationObject(0)
            info.Set(SDDP.TIME_STEPS(), self.steps, len(self.steps))
            info.Set(SDDP.TIME_RANGE(), [self.steps[0], self.steps[-1]], 2)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        k = 0
        if self.steps and info.Has(SDDP.UPDATE_TIME_STEP()):
            t = info.Get(SDDP.UPDATE_TIME_STEP())
            k = min(range(len(self.steps)), key=lambda i: abs(self.steps[i] - t))
        out = vtkUnstructuredGrid.GetData(outInfo)
        out.ShallowCopy(self.surfaces[k])
        if self.steps:
            out.GetInformation().Set(out.DATA_TIME_STEP(), self.steps[k])
        return 1


def main(argv=None):
    """python3 -m dicraster.distribute N COMMAND ...: COMMAND on N ranks of this machine, with
    LOCAL_MPIRUN_OPTIONS and LOCAL_MPIRUN_ENVIRONMENT (e.g. N pvbatch --symmetric script.py)."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2 or not argv[0].isdigit() or int(argv[0]) < 1:
        print("usage: python3 -m dicraster.distribute N COMMAND [ARGS ...]", file=sys.stderr)
        return 2
    launch = local_mpirun(int(argv[0]), argv[1:])
    if launch is None:
        print("dicraster.distribute: mpirun (Open MPI) is not installed", file=sys.stderr)
        return 1
    command, env = launch
    os.execvpe(command[0], command, env)


if __name__ == "__main__":
    sys.exit(main())
