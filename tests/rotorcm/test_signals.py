"""rotorcm.signals: quantity topics and the sensor-set parser."""

from __future__ import annotations

import pytest

from rotorcm.errors import ParameterError
from rotorcm.signals import SENSOR_QUANTITIES, Quantity, parse_sensors


def test_quantity_topics_are_the_node_topics():
    assert [q.topic for q in SENSOR_QUANTITIES] == [
        "vibration/displacement", "vibration/velocity", "vibration/acceleration"]
    assert Quantity.FORCE.topic == "excitation/force"


def test_parse_sensors_orders_and_accepts_lists():
    assert parse_sensors("acceleration, displacement") == (Quantity.DISPLACEMENT,
                                                           Quantity.ACCELERATION)
    assert parse_sensors(["VELOCITY"]) == (Quantity.VELOCITY,)


@pytest.mark.parametrize("bad", ["", "disp", "displacement,displacement", "force", " , "])
def test_parse_sensors_rejects_with_the_parameter_name(bad):
    with pytest.raises(ParameterError, match="--sensors") as err:
        parse_sensors(bad, name="--sensors")
    assert "displacement, velocity, acceleration" in str(err.value)
