"""rotorcm.errors: one hierarchy, messages bound to the parameter, value and allowed range."""

from __future__ import annotations

import pytest

from rotorcm.errors import (
    BagError,
    NotAvailableError,
    ParameterError,
    PresetError,
    RotorcmError,
    SignalError,
)


@pytest.mark.parametrize("cls", [BagError, NotAvailableError, ParameterError, PresetError,
                                 SignalError])
def test_every_error_is_a_rotorcm_error(cls):
    assert issubclass(cls, RotorcmError)


def test_parameter_error_names_parameter_value_and_range():
    err = ParameterError("clearance_m", -1e-6, "[0, 1e-3]")
    assert str(err) == "invalid parameter clearance_m=-1e-06: allowed [0, 1e-3]"
    assert (err.name, err.value, err.allowed) == ("clearance_m", -1e-6, "[0, 1e-3]")
    assert isinstance(err, ValueError)  # callers catching ValueError keep working


def test_preset_error_prints_its_message_not_a_repr():
    err = PresetError("unknown preset 'x'; choose one of jis6306, skf6205")
    assert str(err) == "unknown preset 'x'; choose one of jis6306, skf6205"
    assert isinstance(err, KeyError) and str(PresetError()) == ""


def test_signal_error_is_a_value_error_and_bag_error_is_not():
    assert issubclass(SignalError, ValueError)
    assert not issubclass(BagError, ValueError)
