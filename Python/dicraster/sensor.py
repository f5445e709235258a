"""The camera sensor model of render_sequence (sensor=...): Core's dicraster::SensorModel
(dicraster/sensor_model.hpp) as vtkDICRasterFilter's Sensor* properties, with defaults that fit
the image files render_sequence writes.

The stages, in order, each off unless set: a Gaussian point spread (psf_sigma_px); photo-electrons
with the gain electrons_per_unit (per unit of the rendered intensity, e.g. per grey level of an
8-bit texture), electrons_per_dn (per grey level of the output file, EMVA 1288's 1 / K: what a
camera's data sheet gives, independent of the texture's type), or full_well_electrons /
input_full_scale; Poisson shot noise (shot_noise);
saturation at full_well_electrons; Gaussian read noise (read_noise_electrons, electrons); then
D = dn_per_unit * I + black_level, rounded and clamped to the file's [0, 2^bit_depth - 1]. The
noise of frame f, camera c is drawn with Core's sensorSeed(seed, f, c), f the frame number (the
time step's index in the source's TIME_STEPS), so a sequence is reproducible file by file.
"""
import dataclasses
import math

# Python field -> vtkDICRasterFilter property.
PROPERTIES = {
    "psf_sigma_px": "SensorPSFSigma",
    "electrons_per_unit": "SensorElectronsPerUnit",
    "input_full_scale": "SensorInputFullScale",
    "full_well_electrons": "SensorFullWellElectrons",
    "shot_noise": "SensorShotNoise",
    "read_noise_electrons": "SensorReadNoiseElectrons",
    "dn_per_unit": "SensorDNPerUnit",
    "black_level": "SensorBlackLevel",
    "bit_depth": "SensorBitDepth",
    "seed": "SensorSeed",
}


@dataclasses.dataclass
class SensorModel:
    """render_sequence's sensor=. None for dn_per_unit, input_full_scale and bit_depth means
    "from the output": see resolve()."""
    psf_sigma_px: float = 0.0
    electrons_per_unit: float = 0.0
    electrons_per_dn: float = 0.0
    input_full_scale: float = None
    full_well_electrons: float = 0.0
    shot_noise: bool = False
    read_noise_electrons: float = 0.0
    dn_per_unit: float = None
    black_level: float = 0.0
    bit_depth: int = None
    seed: int = 0


def as_sensor_model(sensor):
    """A SensorModel from None (-> None), a SensorModel or a dict of its fields. Raises
    TypeError for anything else or an unknown field, ValueError for a negative or non-finite
    value, naming the field."""
    if sensor is None:
        return None
    if isinstance(sensor, SensorModel):
        model = dataclasses.replace(sensor)
    elif isinstance(sensor, dict):
        fields = [f.name for f in dataclasses.fields(SensorModel)]
        unknown = sorted(set(sensor) - set(fields))
        if unknown:
            raise TypeError(f"sensor: unknown field {unknown[0]!r} (fields: "
                            f"{', '.join(fields)})")
        model = SensorModel(**sensor)
    else:
        raise TypeError(f"sensor must be None, a dict or a dicraster.SensorModel, got "
                        f"{type(sensor).__name__}")
    for field in dataclasses.fields(model):
        value = getattr(model, field.name)
        if value is None:
            continue
        if field.name == "shot_noise":
            if not isinstance(value, (bool, int)):
                raise TypeError(f"sensor shot_noise must be True or False, got {value!r}")
            continue
        if field.name in ("bit_depth", "seed"):
            if isinstance(value, bool) or not isinstance(value, int):
                raise TypeError(f"sensor {field.name} must be an integer, got {value!r}")
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"sensor {field.name} must be a number, got {value!r}")
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"sensor {field.name} must be finite and >= 0, got {value!r}")
    if model.dn_per_unit is not None and model.dn_per_unit <= 0:
        raise ValueError(f"sensor dn_per_unit must be positive, got {model.dn_per_unit!r}")
    if model.bit_depth is not None and not 8 <= model.bit_depth <= 16:
        raise ValueError(f"sensor bit_depth must be 8 ... 16, got {model.bit_depth!r}")
    if model.electrons_per_dn > 0 and model.electrons_per_unit > 0:
        raise ValueError("sensor: give electrons_per_unit or electrons_per_dn, not both")
    return model


def resolve(model, bit_depth, lo_hi):
    """The model as the filter applies it, for files of `bit_depth` bits whose grey levels
    would otherwise map the intensities (lo, hi) = lo_hi to 0 and 2^bit_depth - 1:

    - bit_depth: the file's (the ADC quantises to exactly what is written);
    - dn_per_unit (None): (2^bit_depth - 1) / (hi - lo), and black_level then includes
      -dn_per_unit * lo, so that without noise the files are the ideal ones' grey levels;
      given, it is used as is and `scale` must not be (the model maps the intensities);
    - electrons_per_dn: becomes electrons_per_unit = electrons_per_dn * dn_per_unit;
    - input_full_scale (None): hi when a full well is given without a gain (the white of the
      grey-level range fills the well), else 0 (unused).

    Returns a dict of the fields (plain JSON values)."""
    top = 2 ** bit_depth - 1
    lo, hi = lo_hi
    values = dataclasses.asdict(model)
    values["bit_depth"] = bit_depth
    values["shot_noise"] = bool(model.shot_noise)
    if model.dn_per_unit is None:
        values["dn_per_unit"] = top / (hi - lo)
        values["black_level"] = model.black_level - values["dn_per_unit"] * lo
        if values["black_level"] < 0:
            raise ValueError(f"sensor: the grey-level range starts at {lo:g} > 0, which with "
                             f"black_level {model.black_level:g} needs a negative offset; give "
                             "dn_per_unit and black_level instead of scale")
    if model.electrons_per_dn > 0:
        values["electrons_per_unit"] = model.electrons_per_dn * values["dn_per_unit"]
    if model.input_full_scale is None:
        values["input_full_scale"] = float(hi) if model.full_well_electrons > 0 and \
            values["electrons_per_unit"] == 0 else 0.0
    return values


def configure(filt, values):
    """Sets the filter's Sensor* properties from resolve()'s dict."""
    for name, prop in PROPERTIES.items():
        getattr(filt, "Set" + prop)(values[name])


def settings(filt):
    """The filter's Sensor* properties as a dict of the fields, or None when every stage is
    off (the ideal images)."""
    if not filt.GetSensorModelEnabled():
        return None
    return {name: getattr(filt, "Get" + prop)() for name, prop in PROPERTIES.items()}
