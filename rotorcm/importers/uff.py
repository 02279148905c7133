"""Reader of Universal File Format (UFF/UNV) type 58 time records, via pyuff.

Each type-58 data set with function type 1 (time response) is one channel; all must share
the sample spacing and the length. The channel name is ``id1`` (the free-text record
name) when the names are distinct, else ``<response node><direction>`` (``1+Z``). The
unit is the ordinate axis label (record 9), the quantity the ordinate's specific data type
(8 displacement, 11 velocity, 12 acceleration, 9/13 force). Data sets of other types (FRFs,
spectra, geometry) are skipped and counted in the metadata.

The abscissa increment is stored with six significant digits (``%13.5e``), so the rate
1/dx is rounded to the nearest 1 Hz when that lies within the stored precision (5e-6
relative); the metadata says so.

References
----------
.. [1] Structural Dynamics Research Corporation, *Universal File Format*, data set 58
   (Function at Nodal DOF); pyuff, https://github.com/ladisk/pyuff.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotorcm.errors import SignalError
from rotorcm.importers.record import RawRecord, stack_channels
from rotorcm.signals import Quantity

__all__ = ["QUANTITY_OF_DATA_TYPE", "read_uff"]

#: UFF specific data type (records 8/9) -> quantity
QUANTITY_OF_DATA_TYPE = {8: Quantity.DISPLACEMENT, 11: Quantity.VELOCITY,
                         12: Quantity.ACCELERATION, 9: Quantity.FORCE, 13: Quantity.FORCE}
_DIRS = {1: "+X", 2: "+Y", 3: "+Z", -1: "-X", -2: "-Y", -3: "-Z", 0: ""}


def _rate(ds: dict, where: str) -> tuple[float, str]:
    n = int(ds.get("num_pts", 0))
    if int(ds.get("abscissa_spacing", 0)) == 1 and float(ds.get("abscissa_inc", 0)) > 0:
        fs, how = 1.0 / float(ds["abscissa_inc"]), "abscissa increment"
    else:
        x = np.asarray(ds.get("x", ()), dtype=np.float64)
        dx = np.diff(x)
        # stored with six digits: each x may be off by 5e-6 |x|
        tol = 1e-3 * float(np.mean(dx)) + 1e-5 * float(np.max(np.abs(x))) if dx.size else 0.0
        if dx.size == 0 or not np.all(dx > 0) or float(np.ptp(dx)) > tol:
            msg = f"{where}: the abscissa is not evenly spaced; a sampled time record is expected"
            raise SignalError(msg)
        fs, how = (n - 1) / (x[-1] - x[0]), "abscissa values"
    near = round(fs)
    if near > 0 and abs(fs - near) <= 5e-6 * fs:
        return float(near), f"{how} (1/dx rounded to 1 Hz: six stored digits)"
    return float(fs), how


def _name(ds: dict) -> str:
    return f"{ds.get('rsp_node', 0)}{_DIRS.get(int(ds.get('rsp_dir', 0)), '')}"


def read_uff(path: str | Path) -> RawRecord:
    """Read the type-58 time records of a Universal File.

    Raises
    ------
    SignalError
        Unreadable or truncated file, no type-58 time record, records that differ in
        length, spacing, unit or quantity, an unevenly spaced abscissa.
    """
    import pyuff

    p = Path(path)
    with p.open("rb") as fh:  # every data set closes with a "    -1" line
        fh.seek(max(0, p.stat().st_size - 80))
        tail = fh.read().rstrip()
    if not tail.endswith(b"-1"):
        msg = (f"{p.name} is truncated or not a Universal File: it does not end with the "
               "data-set delimiter -1")
        raise SignalError(msg)
    try:
        uff = pyuff.UFF(str(p))
        types = [int(t) for t in uff.get_set_types()]
        sets = uff.read_sets() if types else []
    except Exception as exc:  # pyuff raises bare Exception (and others) on bad input
        msg = f"cannot read {p.name} as a Universal File: {exc or type(exc).__name__}"
        raise SignalError(msg) from None
    if isinstance(sets, dict):
        sets = [sets]
    if not sets:
        msg = (f"{p.name} holds no complete Universal File data set (truncated, or not a "
               "UFF file)")
        raise SignalError(msg)
    time = [s for s in sets if int(s.get("type", 0)) == 58 and int(s.get("func_type", 0)) == 1]
    if not time:
        kinds = sorted({f"{s.get('type')}/{s.get('func_type', '-')}" for s in sets})
        msg = (f"{p.name} holds no type-58 time record (function type 1); it holds data set "
               f"type/function {', '.join(kinds)}")
        raise SignalError(msg)
    for k, s in enumerate(time):
        data = np.asarray(s.get("data", ()))
        if data.size != int(s.get("num_pts", -1)):
            msg = (f"{p.name}: data set {k} is truncated ({data.size} of {s.get('num_pts')} "
                   "values)")
            raise SignalError(msg)
        if np.iscomplexobj(data):
            msg = f"{p.name}: data set {k} holds complex values, not a real time record"
            raise SignalError(msg)
    ids = [str(s.get("id1", "")).strip() for s in time]
    names = ids if len(set(ids)) == len(ids) and "NONE" not in ids and all(ids) \
        else [_name(s) for s in time]
    if len(set(names)) != len(names):
        names = [f"{n}#{k}" for k, n in enumerate(names)]
    rates = [_rate(s, f"{p.name} data set {k}") for k, s in enumerate(time)]
    if len({r for r, _ in rates}) > 1:
        msg = f"{p.name}: the time records differ in sample rate ({sorted({r for r, _ in rates})})"
        raise SignalError(msg)
    units = {str(s.get("ordinate_axis_units_lab", "NONE")).strip() for s in time}
    if len(units) > 1:
        msg = f"{p.name}: the time records differ in unit ({', '.join(sorted(units))})"
        raise SignalError(msg)
    unit = units.pop()
    quantities = {QUANTITY_OF_DATA_TYPE.get(int(s.get("ordinate_spec_data_type", 0)))
                  for s in time}
    if len(quantities) > 1:
        msg = f"{p.name}: the time records differ in quantity (ordinate data types)"
        raise SignalError(msg)
    samples = stack_channels([np.asarray(s["data"], dtype=np.float64) for s in time], names,
                             p.name)
    return RawRecord(samples=samples, channel_names=tuple(names), sample_rate_hz=rates[0][0],
                     unit=None if unit in ("", "NONE") else unit, quantity=quantities.pop(),
                     metadata={"source": "uff", "format": "uff", "file": p.name,
                               "datasets": len(time), "skipped_datasets": len(sets) - len(time),
                               "sample_rate_source": rates[0][1]})
