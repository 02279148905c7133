"""WAV reader (rotorcm.importers.wav), files written with soundfile."""

from __future__ import annotations

import numpy as np
import pytest
import soundfile as sf

from rotorcm.errors import SignalError
from rotorcm.importers.wav import read_wav, riff_data_shortfall


def test_float_wav_as_stored_and_pcm_as_full_scale(tmp_path):
    x = np.linspace(-3.0, 3.0, 400)
    sf.write(str(tmp_path / "f.wav"), x, 8000, subtype="DOUBLE")
    raw = read_wav(tmp_path / "f.wav")
    assert raw.sample_rate_hz == 8000.0 and raw.unit is None
    np.testing.assert_array_equal(raw.samples[0], x)
    assert raw.metadata["full_scale"] == "float samples as stored"
    sf.write(str(tmp_path / "p.wav"), x / 4, 8000, subtype="PCM_16")
    raw = read_wav(tmp_path / "p.wav")
    np.testing.assert_allclose(raw.samples[0], x / 4, atol=2.0**-15)
    assert "fractions of full scale" in str(raw.metadata["full_scale"])


def test_truncation_found_from_the_data_chunk(tmp_path):
    sf.write(str(tmp_path / "a.wav"), np.zeros((1000, 2)), 8000, subtype="PCM_16")
    full = (tmp_path / "a.wav").read_bytes()
    assert riff_data_shortfall(tmp_path / "a.wav") == 0
    (tmp_path / "b.wav").write_bytes(full[:-1000])
    assert riff_data_shortfall(tmp_path / "b.wav") == 1000
    with pytest.raises(SignalError, match="truncated: its data chunk lacks 1000 bytes"):
        read_wav(tmp_path / "b.wav")
