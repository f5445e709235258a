"""The single-process parts of distributed rendering: vtkDICRasterFilter.ActiveCamera
renders one camera exactly as a render of every camera does (noise seed included), and refuses
a camera it does not have; the sweep driver's expansion. The MPI runs themselves are in MPI/."""
import numpy as np
import pytest

import dicraster
from dicraster import sweep
from dicraster.vtkerrors import ErrorCollector
from sequence_fixtures import DeformingBlock


def _filter():
    cams = dicraster.stereo_rig(300.0, 20.0, image_size=(64, 48), focal_length_mm=50.0,
                                pixel_size_mm=0.075, target=(10.0, 8.0, 0.0))
    filt = dicraster.vtkDICRasterFilter()
    filt.source = DeformingBlock(3)  # the Python algorithm must outlive the pipeline's use
    filt.SetInputConnection(filt.source.GetOutputPort())
    filt.SetDisplacementArrayName("disp")
    filt.SetShading(filt.SHADING_ANALYTIC)
    filt.SetAnalyticFunction(filt.ANALYTIC_SINUSOIDAL)
    filt.SetOutputTruthArrays(True)
    filt.SetSensorElectronsPerUnit(400.0)
    filt.SetSensorShotNoise(True)
    filt.SetSensorSeed(11)
    for cam in cams:
        filt.AddCamera(cam)
    return filt


def _arrays(block):
    return {name: dicraster.image_to_numpy(block, name)
            for name in ("intensity", "depth", "displacement_px")}


def test_active_camera_renders_that_camera_as_a_full_render_does():
    filt = _filter()
    filt.UpdateTimeStep(2.0)
    full = [_arrays(filt.GetOutput().GetBlock(c)) for c in range(2)]
    assert not np.array_equal(full[0]["intensity"], full[1]["intensity"])
    for c in range(2):
        filt.SetActiveCamera(c)
        filt.UpdateTimeStep(2.0)
        out = filt.GetOutput()
        assert out.GetNumberOfBlocks() == 2
        assert out.GetBlock(1 - c) is None
        for name, expected in full[c].items():
            np.testing.assert_array_equal(_arrays(out.GetBlock(c))[name], expected, err_msg=name)


def test_active_camera_beyond_the_cameras_is_an_error():
    filt = _filter()
    filt.SetActiveCamera(2)
    errors = ErrorCollector(filt)
    filt.UpdateTimeStep(0.0)
    with pytest.raises(Exception, match="ActiveCamera 2 is not a camera"):
        errors.raise_if_any("render")
    errors.close()
    assert filt.GetOutput().GetNumberOfBlocks() == 0


def test_sweep_expands_the_product_in_order():
    spec = {"render": {}, "sweep": {"a": [1, 2], "b": ["x", "y", "z"]}}
    table = sweep.variants(spec)
    assert [p for _, p in table] == [{"a": a, "b": b} for a in (1, 2) for b in "xyz"]
    assert [d for d, _ in table] == [f"variant_{k:04d}" for k in range(6)]
    args = sweep.render_arguments({"render": {"truth": True, "shot-noise": False, "frames": "0-1"}},
                                  {"distortion": "-0.1,0,0,0"}, "o", True, False, True)
    assert args == ["render", "--truth", "--frames=0-1", "--distortion=-0.1,0,0,0", "--out", "o",
                    "--mpi", "--quiet"]
