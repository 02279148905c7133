"""Reader of any MATLAB .mat file (v4, v5, v7), via scipy.io.loadmat.

``variable`` names the samples: a top-level variable (``x``) or a struct field, dotted
(``bearing.gs`` of the MFPT bearing records, nested to any depth). Without it, the file's
only numeric non-scalar variable is taken. A vector is one channel; a matrix holds one
channel per column along its longer dimension (MATLAB's samples-in-rows layout; a 2 x n
matrix is read as two channels too). Strings, cells, logical and complex arrays and arrays of
more than two dimensions are refused.

The sample rate is ``--sample-rate``, else a scalar sibling of the variable named
``sr``, ``fs``, ``Fs``, ``sample_rate``, ``sampling_rate`` or ``SampleRate`` (the struct's field
next to ``gs``, or a top-level variable), recorded as the source in the metadata.

MATLAB v7.3 files are HDF5 files (after a 512-byte header), which scipy does not read:
with h5py installed they are read through it (datasets transposed back from HDF5's row-major
order, groups of ``MATLAB_class`` struct as structs, char and logical arrays marked by
their class); without h5py the error says so and how to re-save as v7
(``save(FILE, '-v7')``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotorcm.errors import NotAvailableError, SignalError
from rotorcm.importers.record import RawRecord

__all__ = ["RATE_NAMES", "is_mat_v73", "read_mat", "resolve_variable"]

#: names of a sibling scalar holding the sample rate (Hz)
RATE_NAMES = ("sr", "fs", "Fs", "FS", "sample_rate", "sampling_rate", "SampleRate",
              "sample_rate_hz")


def is_mat_v73(path: Path) -> bool:
    """The file starts with the MATLAB 7.3 (HDF5) header text."""
    with path.open("rb") as fh:
        return fh.read(128).startswith(b"MATLAB 7.3")


def _v73_error(path: Path) -> NotAvailableError:
    msg = (f"{path.name} is a MATLAB v7.3 (HDF5) file: reading it needs h5py, which is not "
           f"installed (pip install h5py), or re-save it in MATLAB with save('{path.name}', "
           "'-v7', ...)")
    return NotAvailableError(msg)


def _h5_value(obj: object) -> object:
    """One HDF5 object of a v7.3 file as loadmat(simplify_cells=True) would give it."""
    import h5py

    cls = obj.attrs.get("MATLAB_class", b"")  # type: ignore[attr-defined]
    cls = cls.decode() if isinstance(cls, bytes) else str(cls)
    if isinstance(obj, h5py.Group):
        return {k: _h5_value(obj[k]) for k in obj if not k.startswith("#")}
    data = np.asarray(obj[()])  # type: ignore[index]
    if obj.attrs.get("MATLAB_empty", 0):  # type: ignore[attr-defined]
        return np.zeros(0)
    if cls == "char":
        return "".join(chr(int(c)) for c in data.T.reshape(-1))
    if cls in ("cell", "struct") or data.dtype.kind == "O":
        return np.empty(0, dtype=object)  # a cell array (of references): no samples
    if data.dtype.names and {"real", "imag"} <= set(data.dtype.names):
        data = data["real"] + 1j * data["imag"]
    data = data.T  # MATLAB is column-major: h5py sees the transposed shape
    return data.astype(bool) if cls == "logical" else data


def _load_v73(path: Path) -> dict:
    try:
        import h5py
    except ImportError:
        raise _v73_error(path) from None
    try:
        with h5py.File(str(path), "r") as f:
            return {k: _h5_value(f[k]) for k in f if not k.startswith("#")}
    except OSError as exc:
        msg = f"cannot read {path.name} as a MATLAB v7.3 (HDF5) file (truncated?): {exc}"
        raise SignalError(msg) from None


def _user_keys(d: dict) -> list[str]:
    return sorted(k for k in d if not k.startswith("__"))


def resolve_variable(mat: dict, variable: str, where: str) -> tuple[object, dict, str]:
    """(value, the dict holding it, dotted path) of ``variable`` in a loaded .mat dict.

    Raises
    ------
    SignalError
        A missing variable or field (lists what there is), or a field of a non-struct.
    """
    parts = variable.split(".")
    holder: dict = mat
    for k, part in enumerate(parts):
        name = ".".join(parts[:k]) or where
        if not isinstance(holder, dict):
            msg = f"{where}:{'.'.join(parts[:k])} is not a struct, it has no field {part!r}"
            raise SignalError(msg)
        if part not in holder:
            kind = "variable" if k == 0 else "field"
            msg = (f"{name} has no {kind} {part!r}; it holds "
                   f"{', '.join(_user_keys(holder)) or 'nothing'}")
            raise SignalError(msg)
        value = holder[part]
        if k < len(parts) - 1:
            holder = value
    return value, holder, variable


def _samples(value: object, where: str) -> tuple[np.ndarray, str]:
    if isinstance(value, dict):
        msg = (f"{where} is a struct with fields {', '.join(_user_keys(value))}: name the "
               f"field, e.g. --variable {where.split(':')[-1]}.{_user_keys(value)[0]}"
               if value else f"{where} is an empty struct")
        raise SignalError(msg)
    if not isinstance(value, np.ndarray):
        msg = f"{where} is a {type(value).__name__} ({value!r:.40}), not a numeric array"
        raise SignalError(msg)
    kind = value.dtype.kind
    what = {"U": "a string (char array)", "S": "a string (char array)",
            "O": "a cell array or struct array", "V": "a struct", "b": "a logical array",
            "c": "complex numbers (a real sampled signal is expected)"}.get(kind)
    if what is not None or kind not in "iuf":
        msg = f"{where} holds {what or f'dtype {value.dtype}'}, not real numbers"
        raise SignalError(msg)
    a = np.squeeze(value)
    if a.ndim == 0:
        msg = f"{where} is a scalar ({a.item()!r}), not a sampled signal"
        raise SignalError(msg)
    if a.ndim > 2:
        msg = f"{where} has shape {value.shape}: a vector or a matrix of channels is expected"
        raise SignalError(msg)
    if a.ndim == 1:
        return a.astype(np.float64)[np.newaxis, :], f"vector of {a.size}"
    rows, cols = a.shape
    if rows >= cols:
        layout = f"{rows} x {cols}: one channel per column"
        return np.ascontiguousarray(a.T, dtype=np.float64), layout
    return a.astype(np.float64), f"{rows} x {cols}: one channel per row"


def _rate(holder: dict, prefix: str, where: str) -> tuple[float | None, str | None]:
    for name in RATE_NAMES:
        if name in holder:
            v = holder[name]
            arr = np.asarray(v) if isinstance(v, (np.ndarray, int, float)) else None
            if arr is None or arr.dtype.kind not in "iuf" or arr.size != 1:
                continue
            fs = float(arr.reshape(-1)[0])
            if np.isfinite(fs) and fs > 0:
                return fs, f"variable {prefix}{name}"
            msg = f"{where}: {prefix}{name} = {fs!r} is no sample rate; pass --sample-rate"
            raise SignalError(msg)
    return None, None


def read_mat(path: str | Path, *, variable: str | None = None) -> RawRecord:
    """Read one variable (or struct field) of a .mat file as channels.

    Raises
    ------
    SignalError
        Unreadable or truncated file, missing variable or field (lists what there is), data
        that are not a real vector or matrix, no variable given and not exactly one candidate.
    NotAvailableError
        A MATLAB v7.3 (HDF5) file without h5py installed.
    """
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    p = Path(path)
    v73 = is_mat_v73(p)
    if not v73:
        try:
            mat = loadmat(str(p), simplify_cells=True)
        except NotImplementedError:  # scipy's answer to an HDF5 file with another header
            v73 = True
        except (ValueError, OSError, MatReadError, TypeError, IndexError, EOFError) as exc:
            msg = f"cannot read {p.name} as a MATLAB file (truncated or not a .mat file): {exc}"
            raise SignalError(msg) from None
    if v73:
        mat = _load_v73(p)
    if variable is None:
        found = [k for k in _user_keys(mat) if isinstance(mat[k], np.ndarray)
                 and mat[k].dtype.kind in "iuf" and mat[k].size > 1]
        if len(found) != 1:
            msg = (f"{p.name} holds {', '.join(_user_keys(mat)) or 'no variable'}: pass "
                   "--variable NAME (a struct field as NAME.FIELD, e.g. bearing.gs)")
            raise SignalError(msg)
        variable = found[0]
    value, holder, dotted = resolve_variable(mat, variable, p.name)
    where = f"{p.name}:{dotted}"
    samples, layout = _samples(value, where)
    prefix = dotted.rsplit(".", 1)[0] + "." if "." in dotted else ""
    fs, fs_source = _rate(holder, prefix, where)
    last = dotted.rsplit(".", 1)[-1]
    names = (last,) if samples.shape[0] == 1 else tuple(f"{last}_{k}"
                                                         for k in range(samples.shape[0]))
    meta: dict[str, object] = {"source": "mat", "format": "mat", "file": p.name,
                               "variable": dotted, "layout": layout,
                               "mat_version": "7.3 (HDF5, via h5py)" if v73 else "4-7 (scipy)"}
    if fs_source:
        meta["sample_rate_source"] = fs_source
    return RawRecord(samples=samples, channel_names=names, sample_rate_hz=fs, unit=None,
                     metadata=meta)
