"""Reader for the Case Western Reserve University (CWRU) bearing data .mat files.

Each CWRU file ``<nnn>.mat`` (or a renamed copy ending in ``_<nnn>.mat``) holds the
variables ``X<nnn>_DE_time``, ``X<nnn>_FE_time``, ``X<nnn>_BA_time`` (accelerometers on the
drive end, fan end and base, in g, column vectors) and ``X<nnn>RPM``. The channel is taken
**by the name built from the file number**, never as "the first key matching", because some
CWRU files hold copies of other records' variables (``99.mat`` holds ``X098_DE_time``).

Sample rate: CWRU does not store it. It is inferred from the file name prefix ``12k``/``48k``
or, for the normal baselines 97–100, 48 kHz (verified for 97 in the shared MANIFEST);
otherwise the caller must pass it.

Samples are converted from g to m/s² (``g0 = 9.80665 m/s²``, SI) unless ``keep_g=True``.

References
----------
.. [1] CWRU Bearing Data Center, https://engineering.case.edu/bearingdatacenter.
.. [2] W. A. Smith, R. B. Randall, "Rolling element bearing diagnostics using the Case
   Western Reserve University data: A benchmark study", MSSP 64–65 (2015) 100–131.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rotorcm.errors import SignalError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock
from rotorcm.validation import check_choice, check_range

__all__ = ["CHANNELS", "STANDARD_GRAVITY_M_S2", "CwruRecord", "file_number", "read_cwru"]

#: accelerometer channels of a CWRU record: drive end, fan end, base
CHANNELS = ("DE", "FE", "BA")
#: standard gravity used to convert g to m/s² (m/s²)
STANDARD_GRAVITY_M_S2 = 9.80665
#: CWRU normal baselines (0–3 hp), recorded at 48 kHz (Smith & Randall 2015, Table A1)
_NORMAL_48K = frozenset({97, 98, 99, 100})


@dataclass(frozen=True, slots=True)
class CwruRecord:
    """One imported CWRU record.

    Attributes
    ----------
    block : VibrationBlock
        One channel, quantity ACCELERATION, unit ``m/s^2`` (or ``g``).
    shaft : ShaftReference
        Constant-speed reference from the stored rpm (no keyphasor instants).
    number : int
        CWRU file number.
    rpm : float
        Shaft speed used (rev/min).
    metadata : dict
        What was read and assumed (file, variable, sample rate and its source, rpm source,
        bearing preset, unit conversion); stored as bag metadata by ``rotorcm import``.
    """

    block: VibrationBlock = field(repr=False)
    shaft: ShaftReference = field(repr=False)
    number: int
    rpm: float
    metadata: dict[str, object]


def file_number(path: str | Path) -> int:
    """CWRU file number from a file name: the last integer before ``.mat`` (``…_105.mat``).

    Raises
    ------
    SignalError
        The name does not end in a number.
    """
    m = re.search(r"(\d+)\.mat$", Path(path).name, flags=re.IGNORECASE)
    if not m:
        msg = (f"cannot take the CWRU file number from {Path(path).name!r}: expected a name "
               "ending in <number>.mat (e.g. 105.mat or 12k_Drive_End_IR007_0_105.mat)")
        raise SignalError(msg)
    return int(m.group(1))


def _sample_rate(name: str, number: int, given: float | None) -> tuple[float, str]:
    if given is not None:
        return check_range("sample_rate_hz", given, 0.0, lo_open=True), "given"
    low = name.lower()
    if low.startswith("12k"):
        return 12_000.0, "file name prefix 12k"
    if low.startswith("48k"):
        return 48_000.0, "file name prefix 48k"
    if number in _NORMAL_48K:
        return 48_000.0, "CWRU normal baselines 97-100 are 48 kHz"
    msg = (f"sample rate of {name!r} is unknown (no 12k/48k prefix, not a normal baseline); "
           "pass sample_rate_hz (12000 or 48000)")
    raise SignalError(msg)


def _real_vector(value: object, where: str) -> np.ndarray:
    """The samples of a .mat variable as a float64 vector; anything else is a SignalError.

    A MATLAB string (char array), cell array or struct, a logical array, complex numbers
    (whose imaginary part a conversion would silently drop) and a matrix with more than
    one column are refused, naming the variable and what it holds.
    """
    if not isinstance(value, np.ndarray):
        msg = f"{where} is a {type(value).__name__}, not a numeric array"
        raise SignalError(msg)
    kind = value.dtype.kind
    what = {"U": "a string (char array)", "S": "a string (char array)",
            "O": "a cell array or struct", "V": "a struct", "b": "a logical array",
            "c": "complex numbers (a real sampled signal is expected; importing would drop "
                 "the imaginary part)"}.get(kind)
    if what is not None or kind not in "iuf":
        msg = f"{where} holds {what or f'dtype {value.dtype}'}, not real numbers"
        raise SignalError(msg)
    if sum(n > 1 for n in value.shape) > 1:
        msg = (f"{where} has shape {value.shape}: one channel (a vector) is expected, not a "
               "matrix")
        raise SignalError(msg)
    return value.astype(np.float64).reshape(-1)


def _rpm_value(value: object, where: str) -> float:
    """The stored shaft speed: one finite, positive real number (rev/min)."""
    v = _real_vector(value, where)
    if v.size != 1 or not (math.isfinite(v[0]) and v[0] > 0):
        msg = (f"{where} must hold one finite shaft speed > 0 rev/min, got "
               f"{v.tolist() if v.size <= 4 else f'{v.size} values'}; pass rpm")
        raise SignalError(msg)
    return float(v[0])


def read_cwru(
    path: str | Path,
    *,
    channel: str = "DE",
    rpm: float | None = None,
    sample_rate_hz: float | None = None,
    bearing: str = "skf6205",
    keep_g: bool = False,
    stamp_ns: int = 0,
) -> CwruRecord:
    """Read one CWRU .mat file.

    Parameters
    ----------
    path : str or Path
        The .mat file.
    channel : {"DE", "FE", "BA"}
        Accelerometer (drive end, fan end, base).
    rpm : float, optional
        Shaft speed (rev/min); default the ``X<nnn>RPM`` value of the file.
    sample_rate_hz : float, optional
        Sample rate (Hz); default from the file name (see module docstring).
    bearing : str
        Bearing preset recorded in the metadata (``skf6205`` = CWRU drive end).
    keep_g : bool
        Keep samples in g instead of converting to m/s².
    stamp_ns : int
        Time stamp of the first sample (ns).

    Returns
    -------
    CwruRecord

    Raises
    ------
    SignalError
        Missing file, unreadable .mat, missing channel or rpm (the message lists the
        variables the file holds for this number), non-finite samples, data or rpm that
        are not real numbers (a string, cell array, struct, complex values, a matrix).
    ParameterError
        Unknown channel.
    """
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    p = Path(path)
    check_choice("channel", channel, CHANNELS)
    if not p.is_file():
        msg = f"no such file: {p}"
        raise SignalError(msg)
    number = file_number(p)
    try:
        mat = loadmat(p)
    except (ValueError, OSError, NotImplementedError, MatReadError) as exc:
        msg = f"cannot read {p.name} as a MATLAB file: {exc}"
        raise SignalError(msg) from None
    var = f"X{number:03d}_{channel}_time"
    if var not in mat:
        have = sorted(k for k in mat if not k.startswith("__"))
        msg = f"{p.name} has no variable {var!r} (channel {channel}); it holds {', '.join(have)}"
        raise SignalError(msg)
    x = _real_vector(mat[var], f"{p.name}:{var}")
    if x.size == 0 or not np.all(np.isfinite(x)):
        msg = f"{p.name}:{var} is empty or holds NaN/inf samples"
        raise SignalError(msg)
    rpm_var = f"X{number:03d}RPM"
    if rpm is not None:
        speed_rpm, rpm_source = check_range("rpm", rpm, 0.0, lo_open=True), "given"
    elif rpm_var in mat:
        speed_rpm, rpm_source = _rpm_value(mat[rpm_var], f"{p.name}:{rpm_var}"), rpm_var
    else:
        msg = f"{p.name} has no {rpm_var}; pass rpm"
        raise SignalError(msg)
    fs, fs_source = _sample_rate(p.name, number, sample_rate_hz)
    unit = "g" if keep_g else Quantity.ACCELERATION.si_unit
    samples = x if keep_g else x * STANDARD_GRAVITY_M_S2
    frame = f"cwru_{channel.lower()}"
    block = VibrationBlock(stamp_ns=int(stamp_ns), frame_id=frame,
                           quantity=Quantity.ACCELERATION, unit=unit, sample_rate_hz=fs,
                           first_sample_index=0, channel_names=(channel,),
                           samples=samples[np.newaxis, :])
    shaft = ShaftReference(stamp_ns=int(stamp_ns), frame_id="shaft",
                           keyphasor_ns=np.zeros(0, dtype=np.int64), first_revolution_index=0,
                           shaft_speed_hz=speed_rpm / 60.0, shaft_angle_rad=0.0,
                           interval_s=x.size / fs)
    meta: dict[str, object] = {
        "source": "cwru", "file": p.name, "number": number, "variable": var,
        "channel": channel, "sample_rate_hz": fs, "sample_rate_source": fs_source,
        "rpm": speed_rpm, "rpm_source": rpm_source, "bearing": bearing,
        "quantity": "acceleration", "unit": unit,
        "conversion": "none (g)" if keep_g else f"g * {STANDARD_GRAVITY_M_S2} m/s^2",
        "n_samples": int(x.size),
    }
    return CwruRecord(block=block, shaft=shaft, number=number, rpm=speed_rpm, metadata=meta)
