"""The camera sensor model in the product: vtkDICRasterFilter's Sensor* properties,
render_sequence(sensor=...) and the command line's noise options. The references are
independent of the code: Poisson statistics (variance = mean / gain in rendered units, integer
electron counts), the ADC's round-and-clamp formula applied here with NumPy to the ideal image,
and the bytes of the ideal image itself. Run with
    cmake/with-env.sh build/env.sh /usr/bin/python3 -m pytest -q Python/Testing/test_sensor_model.py
"""
import json
import math
import os

import numpy as np
import pytest
import vtkmodules.vtkCommonDataModel as dm

import dicraster
from dicraster.timeseries import TimeSeriesSource
from filter_reference import camera, image, make_filter, run_expecting_error, sensor, ugrid
from sequence_fixtures import run, subprocess_tests, write_exodus

W, H = 200, 160  # 32000 pixels: sample variances to better than 1 % (one standard error)
SENSOR_DEFAULTS = dict(SensorPSFSigma=0.0, SensorElectronsPerUnit=0.0, SensorInputFullScale=0.0,
                       SensorFullWellElectrons=0.0, SensorShotNoise=False,
                       SensorReadNoiseElectrons=0.0, SensorDNPerUnit=1.0, SensorBlackLevel=0.0,
                       SensorBitDepth=0)


def big_quad():
    """A quad4 at z = 0 that covers the whole sensor (the camera sees |x| < 11.2, |y| < 8.9),
    with a point array "ramp" for nodal shading."""
    points = [(-14.0, -11.0, 0.0), (14.0, -11.0, 0.0), (14.0, 11.0, 0.0), (-14.0, 11.0, 0.0)]
    return ugrid(points, [(dm.VTK_QUAD, [0, 1, 2, 3])], [("ramp", [3.0, 40.0, 140.0, 17.0])])


def flat(level, **settings):
    f = make_filter(big_quad(), [camera(w=W, h=H)], SubSampling=1,
                    AnalyticParameters=(level, 0.0, 0.0, 0.0, 0.0, 0.0), **settings)
    f.Update()
    return f


def values(f, block=0):
    return sensor(image(f, block)).astype(float)


class StaticSequence(TimeSeriesSource):
    """big_quad() at times 0, 1, 2: the same ideal image every frame."""

    def __init__(self):
        super().__init__([0.0, 1.0, 2.0])

    def frame(self, t):
        return big_quad()


# ---------------------------------------------------------------------------------------------
# vtkDICRasterFilter


def test_model_off_is_the_ideal_image_bit_for_bit():
    settings = dict(Shading=dicraster.vtkDICRasterFilter.SHADING_NODAL, NodalArrayName="ramp",
                    SubSampling=2)
    ideal = make_filter(big_quad(), [camera(w=W, h=H)], **settings)
    ideal.Update()
    reference = values(ideal)
    assert reference.std() > 10  # a real image, not a constant
    # The defaults set explicitly (and a seed, which alone turns nothing on) ...
    explicit = make_filter(big_quad(), [camera(w=W, h=H)], SensorSeed=5, **settings,
                           **SENSOR_DEFAULTS)
    assert not explicit.GetSensorModelEnabled()
    explicit.Update()
    # ... and stages turned on, rendered, then off again.
    toggled = make_filter(big_quad(), [camera(w=W, h=H)], SensorShotNoise=True,
                          SensorElectronsPerUnit=3.0, SensorBitDepth=12, SensorPSFSigma=1.0,
                          **settings)
    toggled.Update()
    assert toggled.GetSensorModelEnabled() and not np.array_equal(values(toggled), reference)
    for key, value in SENSOR_DEFAULTS.items():
        getattr(toggled, "Set" + key)(value)
    toggled.Update()
    for f in (explicit, toggled):
        assert values(f).tobytes() == reference.tobytes()
    # Output scaling alone: D = dn I + black, nothing else.
    scaled = make_filter(big_quad(), [camera(w=W, h=H)], SensorDNPerUnit=2.5,
                         SensorBlackLevel=3.0, **settings)
    scaled.Update()
    assert np.allclose(values(scaled), 2.5 * reference + 3.0, rtol=1e-14, atol=1e-12)


def test_shot_noise_variance_is_poisson():
    # Flat field I = 40 at 2.5 e- per unit: 100 e- a pixel, Poisson, so in rendered units
    # mean 40 and variance mean / gain = 16.
    gain, level = 2.5, 40.0
    f = flat(level, SensorShotNoise=True, SensorElectronsPerUnit=gain, SensorSeed=3)
    v = values(f)
    n = v.size
    electrons = v * gain
    assert np.abs(electrons - np.round(electrons)).max() < 1e-9  # whole photo-electrons
    var = level / gain
    assert abs(v.mean() - level) < 5 * math.sqrt(var / n), v.mean()
    # The sample variance's standard error is var sqrt(2 / (n - 1)) for a near-normal count.
    assert abs(v.var(ddof=1) - var) < 5 * var * math.sqrt(2.0 / (n - 1)), v.var(ddof=1)
    # Neighbouring pixels are independent draws.
    r = np.corrcoef(v[:, :-1].ravel(), v[:, 1:].ravel())[0, 1]
    assert abs(r) < 5 / math.sqrt(n), r


def test_read_noise_standard_deviation():
    f = flat(500.0, SensorElectronsPerUnit=1.0, SensorReadNoiseElectrons=3.0, SensorSeed=9)
    v = values(f)
    assert abs(v.mean() - 500.0) < 5 * 3.0 / math.sqrt(v.size)
    assert abs(v.std(ddof=1) / 3.0 - 1.0) < 5 / math.sqrt(2.0 * (v.size - 1))


def test_same_seed_same_bits_other_frame_or_camera_other_noise():
    def run_filter(seed):
        source = StaticSequence()
        f = dicraster.vtkDICRasterFilter()
        f.SetInputConnection(source.GetOutputPort())
        for name in ("left", "right"):  # identical cameras: identical ideal images
            f.AddCamera(camera(name, w=W, h=H))
        f.SetSubSampling(1)
        f.SetAnalyticParameters(30.0, 0, 0, 0, 0, 0)
        f.SetSensorShotNoise(True)
        f.SetSensorElectronsPerUnit(5.0)
        f.SetSensorSeed(seed)
        frames = {}
        for t in (1.0, 2.0, 1.0, 0.0):
            f.UpdateTimeStep(t)
            frames.setdefault(t, []).append([values(f, c).copy() for c in (0, 1)])
        return frames

    a, b, other = run_filter(7), run_filter(7), run_filter(8)
    first = a[1.0][0]
    assert np.array_equal(a[1.0][1][0], first[0]) and np.array_equal(a[1.0][1][1], first[1])
    for t in (0.0, 1.0, 2.0):  # another filter, the same seed: the same bits
        assert all(np.array_equal(x, y) for x, y in zip(a[t][0], b[t][0]))
    assert not np.array_equal(first[0], first[1])  # camera 0 vs camera 1
    assert not np.array_equal(first[0], a[2.0][0][0])  # frame 1 vs frame 2
    assert not np.array_equal(a[0.0][0][0], a[2.0][0][0])
    assert not np.array_equal(first[0], other[1.0][0][0])  # another seed
    # Independent draws: the difference of two frames has twice the Poisson variance.
    d = first[0] - a[2.0][0][0]
    assert abs(d.var() / (2 * 30.0 / 5.0) - 1.0) < 0.05, d.var()


def test_bit_depth_12_is_integer_levels_in_range():
    settings = dict(Shading=dicraster.vtkDICRasterFilter.SHADING_NODAL, NodalArrayName="ramp",
                    SubSampling=2)
    ideal = make_filter(big_quad(), [camera(w=W, h=H)], **settings)
    ideal.Update()
    i = values(ideal)
    dn = 4085.0 / np.percentile(i, 75)  # the brightest quarter saturates
    f = make_filter(big_quad(), [camera(w=W, h=H)], SensorDNPerUnit=dn, SensorBlackLevel=10.0,
                    SensorBitDepth=12, **settings)
    f.Update()
    d = values(f)
    assert (d == np.floor(d)).all() and d.min() >= 0 and d.max() <= 4095
    expected = np.clip(np.floor(dn * i + 10.0 + 0.5), 0, 4095)
    assert (d == 4095).any() and (d < 4095).mean() > 0.5  # part saturates, most does not
    # Equal but where 30 I + 10 lies within rounding of a half level.
    differ = d != expected
    assert np.abs(d - expected).max() <= 1 and differ.sum() <= 2, np.argwhere(differ)[:5]


def test_point_spread_keeps_a_flat_field_and_blurs_an_edge():
    f = flat(20.0, SensorPSFSigma=1.5)
    assert np.abs(values(f) - 20.0).max() < 1e-12
    # A step: a plate over half the sensor (pixel columns >= W / 2 covered exactly) on a zero
    # background. Each row is then the step convolved with the sampled, normalised Gaussian
    # exp(-k^2 / (2 sigma^2)), |k| <= 8 sigma (within 0.3 % of the continuous Phi(x / sigma)),
    # and the total intensity is kept.
    points = [(0.0, -11.0, 0.0), (14.0, -11.0, 0.0), (14.0, 11.0, 0.0), (0.0, 11.0, 0.0)]
    half = ugrid(points, [(dm.VTK_QUAD, [0, 1, 2, 3])])
    sharp = make_filter(half, [camera(w=W, h=H)], SubSampling=1)
    blurred = make_filter(half, [camera(w=W, h=H)], SubSampling=1, SensorPSFSigma=2.0)
    sharp.Update()
    blurred.Update()
    s, b = values(sharp), values(blurred)
    step = (np.arange(W) >= W // 2).astype(float)
    assert (s == step).all()
    k = np.arange(-16, 17)
    g = np.exp(-k**2 / (2 * 2.0**2))
    g /= g.sum()
    expected = np.convolve(np.pad(step, 16, mode="edge"), g, mode="valid")
    assert np.abs(b - expected).max() < 1e-12, np.abs(b - expected).max()
    assert abs(s.sum() - b.sum()) < 1e-9 * s.sum()


@pytest.mark.parametrize("settings, names", [
    (dict(SensorReadNoiseElectrons=-1.0, SensorElectronsPerUnit=1.0),
     ["SensorReadNoiseElectrons", "read_noise_electrons", ">= 0"]),
    (dict(SensorBitDepth=7), ["SensorBitDepth", "8 ... 16"]),
    (dict(SensorBitDepth=17), ["SensorBitDepth"]),
    (dict(SensorShotNoise=True), ["SensorElectronsPerUnit", "gain"]),
    (dict(SensorPSFSigma=float("nan")), ["SensorPSFSigma"]),
    (dict(SensorDNPerUnit=0.0), ["SensorDNPerUnit"]),
    (dict(SensorElectronsPerUnit=2.0, SensorInputFullScale=255.0,
          SensorFullWellElectrons=1e4), ["SensorElectronsPerUnit", "SensorInputFullScale"]),
    (dict(SensorShotNoise=True, SensorElectronsPerUnit=1.0, SensorSeed=-1), ["SensorSeed"]),
])
def test_bad_values_are_errors_naming_the_property(settings, names):
    f = make_filter(big_quad(), [camera()], **settings)
    run_expecting_error(f, *names)


def test_print_self_lists_the_sensor():
    f = make_filter(big_quad(), [camera()], SensorShotNoise=True, SensorBitDepth=12)
    text = str(f)
    for line in ("SensorShotNoise: On", "SensorBitDepth: 12", "SensorDNPerUnit: 1",
                 "SensorSeed: 0", "SensorPSFSigma: 0"):
        assert line in text, line


# ---------------------------------------------------------------------------------------------
# render_sequence(sensor=...)


def decode(path):
    """The image's grey levels and its bits per sample, as the file states them (PNG's IHDR,
    TIFF's BitsPerSample tag 258)."""
    Image = pytest.importorskip("PIL.Image")
    with Image.open(path) as im:
        if im.format == "PNG":
            bits = open(path, "rb").read()[24]
        else:
            bits = im.tag_v2[258]
            bits = bits[0] if isinstance(bits, tuple) else bits
        return np.array(im).astype(np.int64), int(bits)


def test_render_sequence_sensor_12_bit(tmp_path):
    cam = camera("cam0", w=W, h=H)
    common = dict(progress=False, shading="analytic", analytic_parameters=(0.5, 0, 0, 0, 0, 0),
                  subsampling=1, format="png")
    # Ideal 12-bit: full scale 1 (analytic shading) -> 4095, 0.5 -> floor(2047.5 + 0.5).
    ideal = dicraster.render_sequence(big_quad(), cam, tmp_path / "ideal", bit_depth=12, **common)
    a, bits = decode(ideal[-1])
    assert bits == 16 and (a == 2048).all()
    # Shot noise at 2 e- per grey level: 0.5 of full scale is 2047.5 levels, 4095 e-; in grey
    # levels mean 2047.5 and variance 4095 / 2^2.
    sensor_model = dict(shot_noise=True, electrons_per_dn=2.0, bit_depth=12, seed=4)
    files = dicraster.render_sequence(big_quad(), cam, tmp_path / "noisy", sensor=sensor_model,
                                      **common)
    b, bits = decode(files[-1])
    assert bits == 16 and b.max() <= 4095 and b.min() > 255
    n = b.size
    var = 4095 / 4.0 + 1 / 12.0  # plus the ADC's rounding
    assert abs(b.mean() - 2047.5) < 5 * math.sqrt(var / n), b.mean()
    assert abs(b.var(ddof=1) / var - 1) < 5 * math.sqrt(2.0 / (n - 1)), b.var(ddof=1)
    manifest = json.loads((tmp_path / "noisy" / "manifest.json").read_text())
    recorded = manifest["scene"]["options"]["sensor"]
    assert recorded["shot_noise"] is True and recorded["bit_depth"] == 12 and recorded["seed"] == 4
    assert recorded["electrons_per_unit"] == pytest.approx(2.0 * 4095)  # 2 e-/DN x 4095 DN/unit
    assert manifest["scene"]["options"]["bit_depth"] == 12
    # Reproducible: the same model again gives the same file; resuming with another seed is
    # refused (the record's fingerprint holds the model).
    again = dicraster.render_sequence(big_quad(), cam, tmp_path / "again", sensor=sensor_model,
                                      **common)
    assert open(again[-1], "rb").read() == open(files[-1], "rb").read()
    with pytest.raises(ValueError, match="sensor"):
        dicraster.render_sequence(big_quad(), cam, tmp_path / "noisy", resume=True,
                                  sensor=dict(sensor_model, seed=5), **common)
    # A SensorModel dataclass is the same as its dict.
    model = dicraster.SensorModel(shot_noise=True, electrons_per_dn=2.0, bit_depth=12, seed=4)
    same = dicraster.render_sequence(big_quad(), cam, tmp_path / "dataclass", sensor=model,
                                     **common)
    assert open(same[-1], "rb").read() == open(files[-1], "rb").read()


@pytest.mark.parametrize("sensor_model, kwargs, error, match", [
    (dict(read_noise_electrons=-1.0), {}, ValueError, "read_noise_electrons"),
    (dict(bit_depth=7), {}, ValueError, "bit_depth"),
    (dict(bit_depth=12), dict(bit_depth=16), ValueError, "bit_depth"),
    (dict(noise=1.0), {}, TypeError, "noise"),
    (dict(dn_per_unit=10.0), dict(scale=2.0), ValueError, "scale"),
    ("noisy", {}, TypeError, "sensor"),
])
def test_render_sequence_bad_sensor(tmp_path, sensor_model, kwargs, error, match):
    with pytest.raises(error, match=match):
        dicraster.render_sequence(big_quad(), camera("cam0"), tmp_path, progress=False,
                                  sensor=sensor_model, **kwargs)
    assert [f for f in os.listdir(tmp_path) if not f.endswith(".yaml")] == [] \
        if os.path.isdir(tmp_path) else True


# ---------------------------------------------------------------------------------------------
# The command line


@subprocess_tests
def test_cli_writes_16_bit_files_for_bit_depth_12(tmp_path):
    mesh = write_exodus(tmp_path / "block.e", 2)
    out = tmp_path / "out"
    args = ["render", "-i", mesh, "-d", "disp", "--speckle", "4px", "--stereo-angle", "20",
            "--image-size", "96x80", "--bit-depth", "12", "--shot-noise", "--noise-gain", "3",
            "--read-noise", "2", "--black-level", "20", "--noise-seed", "6", "-q", "--out"]
    r = run(*args, out)
    assert r.returncode == 0, r.stderr
    images = sorted(f for f in os.listdir(out) if f.endswith(".tiff"))
    assert images == ["cam0_0000.tiff", "cam0_0001.tiff", "cam1_0000.tiff", "cam1_0001.tiff"]
    for name in images:
        a, bits = decode(out / name)
        assert bits == 16 and a.shape == (80, 96)
        assert a.max() <= 4095 and a.max() > 255, (name, a.max())
        assert a.min() >= 20 - 5 * 2 / 3 - 1  # black level less a few read-noise sigmas
    recorded = json.loads((out / "manifest.json").read_text())["scene"]["options"]["sensor"]
    assert recorded["shot_noise"] and recorded["read_noise_electrons"] == 2.0
    assert recorded["black_level"] == 20.0 and recorded["seed"] == 6
    # The same command again: the same bits.
    r = run(*args, tmp_path / "again")
    assert r.returncode == 0, r.stderr
    for name in images:
        assert (out / name).read_bytes() == (tmp_path / "again" / name).read_bytes()


@subprocess_tests
def test_cli_bad_sensor_options(tmp_path):
    mesh = write_exodus(tmp_path / "block.e", 1)
    common = ["render", "-i", mesh, "-d", "disp", "--speckle", "4px", "--stereo-angle", "20",
              "--image-size", "64x48", "--out", tmp_path / "o"]
    r = run(*common, "--read-noise", "-1", "--noise-gain", "2")
    assert r.returncode == 1 and "--read-noise" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    r = run(*common, "--shot-noise")  # no gain: Core's message, naming what is missing
    assert r.returncode == 1 and "gain" in r.stderr, r.stderr
    r = run(*common, "--bit-depth", "7")
    assert r.returncode == 2 and "--bit-depth" in r.stderr, r.stderr
    assert not (tmp_path / "o").exists() or not any(
        f.endswith(".tiff") for f in os.listdir(tmp_path / "o"))
