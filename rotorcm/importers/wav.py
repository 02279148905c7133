"""Reader of WAV (and FLAC) sound files of vibration, via soundfile (libsndfile).

A WAV file stores no physical unit: integer PCM is read as the fraction of full scale
(−1 … 1), float files as stored. ``--unit`` is required and ``--scale`` gives the value of
full scale in that unit (e.g. a recorder set to ±50 g: ``--scale 50 --unit g``). Channels
are named ``ch0``, ``ch1`` …

libsndfile reads a truncated WAV up to its end without complaint; the RIFF ``data`` chunk
length is compared with the bytes present and a short file is refused.

References
----------
.. [1] Microsoft/IBM, *Multimedia Programming Interface and Data Specifications 1.0* (1991),
   RIFF WAVE; libsndfile, http://libsndfile.github.io/libsndfile/; python-soundfile.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from rotorcm.errors import SignalError
from rotorcm.importers.record import RawRecord

__all__ = ["read_wav", "riff_data_shortfall"]


def riff_data_shortfall(path: Path) -> int:
    """Bytes the RIFF ``data`` chunk declares beyond the end of the file (0: complete or not a
    plain RIFF/WAVE file, e.g. RF64 whose sizes live elsewhere)."""
    size = path.stat().st_size
    with path.open("rb") as fh:
        head = fh.read(12)
        if len(head) < 12 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
            return 0
        pos = 12
        while pos + 8 <= size:
            fh.seek(pos)
            tag, n = struct.unpack("<4sI", fh.read(8))
            if tag == b"data":
                return max(0, pos + 8 + n - size)
            pos += 8 + n + (n & 1)
    return 0


def read_wav(path: str | Path) -> RawRecord:
    """Read all channels of a sound file.

    Raises
    ------
    SignalError
        Not a sound file libsndfile reads, or a truncated WAV.
    """
    import soundfile as sf

    p = Path(path)
    try:
        info = sf.info(str(p))
        data, fs = sf.read(str(p), dtype="float64", always_2d=True)
    except (RuntimeError, sf.LibsndfileError, TypeError, ValueError) as exc:
        msg = f"cannot read {p.name} as a sound file: {exc}"
        raise SignalError(msg) from None
    short = riff_data_shortfall(p)
    if short:
        msg = (f"{p.name} is truncated: its data chunk lacks {short} bytes of the length its "
               f"header declares ({data.shape[0]} frames are present)")
        raise SignalError(msg)
    names = tuple(f"ch{k}" for k in range(data.shape[1]))
    pcm = info.subtype.startswith("PCM") or info.subtype in ("ULAW", "ALAW")
    return RawRecord(samples=np.ascontiguousarray(data.T), channel_names=names,
                     sample_rate_hz=float(fs), unit=None,
                     metadata={"source": "wav", "format": "wav", "file": p.name,
                               "container": info.format, "subtype": info.subtype,
                               "full_scale": "samples are fractions of full scale (+-1)"
                               if pcm else "float samples as stored",
                               "sample_rate_source": "file header"})
