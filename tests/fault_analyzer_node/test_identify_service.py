"""IdentifyBearing on the analyzer node: a stepped sine scripted through the simulator's
excitation parameters is identified from the node's buffers (docs/model.md §7)."""

from __future__ import annotations

import numpy as np
from rclpy.parameter import Parameter
from rotorcm_msgs.srv import IdentifyBearing

from fault_analyzer_node.node import FaultAnalyzerNode
from rotor_sim_node.linearize import reference_coefficients
from rotor_sim_node.node import RotorSimNode
from rotor_sim_node.params import SimParams
from rotorcm.ros.testing import wait_for

FREQS = (400.0, 700.0)
GAP = {"eccentricity_m": 0.0, "radial_gap_m": 5e-6}


def _call(node, client, request):
    fut = client.call_async(request)
    assert wait_for(fut.done, 60.0)
    return fut.result()


def test_identify_service_matches_linearization(ros_graph):
    """Kxx, Kyy from the live buffers within 15 % of the linearized left bearing; a request
    with one excitation direction only is refused with a reason."""
    sim = ros_graph.add(RotorSimNode(context=ros_graph.context, parameter_overrides=[
        Parameter("sample_rate_hz", value=10000.0), Parameter("chunk_samples", value=1000),
        Parameter("real_time_factor", value=0.5),
        *[Parameter(k, value=v) for k, v in GAP.items()]]))
    ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        Parameter("shaft_speed_rpm", value=1000.0)]))
    client = ros_graph.node("client").create_client(
        IdentifyBearing, "/fault_analyzer_node/identify_bearing")
    assert client.wait_for_service(timeout_sec=10.0)
    step_s = 0.2

    def run_for(seconds):
        t_end = sim._stream.time_s + seconds
        assert wait_for(lambda: sim._stream.time_s >= t_end, 60.0)

    run_for(0.1)
    for attempt in range(3):  # a best-effort chunk lost under CI load restarts the buffers
        out = _stepped_sine(sim, client, step_s, check_ill_posed=attempt == 0)
        if out.success:
            break
    assert out.success, out.message
    k = np.array(out.coefficients.stiffness_n_per_m).reshape(2, 2)
    ref = reference_coefficients(SimParams.from_preset("jis6306", **GAP), FREQS,
                                 journal="left")
    ratio = np.diag(k) / np.diag(ref.stiffness_n_per_m)
    assert np.all(np.abs(ratio - 1) < 0.15), ratio
    assert len(out.coefficients.eigenfrequencies_hz) >= 1


def _stepped_sine(sim, client, step_s, *, check_ill_posed):
    """x then y at each frequency via the excitation parameters; returns the service answer."""

    def run_for(seconds):
        t_end = sim._stream.time_s + seconds
        assert wait_for(lambda: sim._stream.time_s >= t_end, 60.0)

    first = check_ill_posed
    for f in FREQS:
        for d in ("x", "y"):
            res = sim.set_parameters([Parameter("excitation_amplitude_n", value=5.0),
                                      Parameter("excitation_frequency_hz", value=f),
                                      Parameter("excitation_direction", value=d),
                                      Parameter("excitation_target", value="journal_left")])
            assert all(r.successful for r in res), [r.reason for r in res]
            run_for(step_s)
            if first:  # one direction only so far: ill-posed, a reason, not a number
                bad = _call(sim, client, IdentifyBearing.Request(mass_kg=4.0,
                                                                 window_s=step_s * 0.9))
                assert not bad.success and bad.message
                first = False
    sim.set_parameters([Parameter("excitation_amplitude_n", value=0.0)])
    return _call(sim, client, IdentifyBearing.Request(mass_kg=4.0, window_s=4 * step_s))
