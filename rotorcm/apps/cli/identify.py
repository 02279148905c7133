"""``rotorcm identify``: bearing stiffness and damping from a stepped-sine excitation bag.

Method of seed 001 (docs/model.md §7, ``docs/identification.md``): per step a harmonic regression of
force and response, then least squares for the 8 entries of K and B, eigenvalues of the
identified model. When the bag carries ``rotorcm.sim_params`` the model's own linearized
coefficients at the excited journal are printed beside the identified ones.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
from pathlib import Path
from typing import Any

from rotorcm.apps.cli._bagcli import bag_not_found

HELP = "identify bearing stiffness and damping from an excitation bag"
DESCRIPTION = """\
Identify the 2x2 stiffness K (N/m) and damping B (N s/m) of a bearing from a stepped-sine
test: force on .../excitation/force (VibrationChunk, quantity FORCE, channels force_x,
force_y) and response on .../vibration/displacement. Prints K, B, eigenvalues, damping
ratios, stability, condition number and, for simulated bags, the linearized reference.

  rotorcm identify BAG [--mass-kg M] [--json]
  rotorcm identify --simulate-to OUT_BAG [--set radial_gap_m=5e-6 ...]   (make + identify)
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm identify``."""
    parser.add_argument("bag", metavar="BAG", nargs="?", help="bag directory or .mcap file")
    parser.add_argument("--mass-kg", type=float, default=None,
                        help="mass of the excited body (kg); default from the bag metadata")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--method", choices=["one_step", "two_step"], default="one_step",
                        help="all 8 coefficients at once, or direct terms first (seed 001)")
    parser.add_argument("--channels", nargs=2, metavar=("X", "Y"), default=None,
                        help="response channels (default from the bag, e.g. journal_l_x "
                        "journal_l_y)")
    parser.add_argument("--force-topic", default=None, help="force topic (default: the one "
                        "ending in excitation/force)")
    parser.add_argument("--displacement-topic", default=None, help="response topic (default: "
                        "the one ending in vibration/displacement)")
    parser.add_argument("--no-refine", action="store_true",
                        help="use the nominal step frequencies (no nonlinear frequency fit)")
    sim = parser.add_argument_group("simulate a test bag first (ball-bearing model)")
    sim.add_argument("--simulate-to", metavar="OUT_BAG", default=None,
                     help="simulate a stepped-sine test into OUT_BAG, then identify it")
    sim.add_argument("--preset", default="jis6306", help="model preset")
    sim.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                     help="model parameter override (repeatable), e.g. radial_gap_m=5e-6")
    sim.add_argument("--frequencies-hz", type=float, nargs="+",
                     default=[400.0, 600.0, 800.0, 1000.0], help="step frequencies (Hz)")
    sim.add_argument("--amplitude-n", type=float, default=5.0, help="force amplitude (N)")
    sim.add_argument("--sample-rate-hz", type=float, default=20000.0, help="sample rate (Hz)")


def validate(args: argparse.Namespace) -> str | None:
    """Exactly one of BAG / --simulate-to; positive mass; KEY=VALUE overrides."""
    if (args.bag is None) == (args.simulate_to is None):
        return "give either BAG or --simulate-to OUT_BAG"
    if problem := bag_not_found(args.bag):
        return problem
    if args.simulate_to is not None and Path(args.simulate_to).exists():
        return f"output bag {args.simulate_to} already exists"
    if args.mass_kg is not None and not (math.isfinite(args.mass_kg) and args.mass_kg > 0):
        return f"--mass-kg must be > 0 kg, got {args.mass_kg}"
    for item in args.sets:
        if "=" not in item:
            return f"--set expects KEY=VALUE, got {item!r}"
    return None


def _simulate(args: argparse.Namespace) -> Path:
    from rotor_sim_node.excitation import SteppedSine, write_stepped_sine_bag
    from rotor_sim_node.params import SimParams

    updates = dict(item.split("=", 1) for item in args.sets)
    updates.setdefault("eccentricity_m", "0")
    updates.setdefault("symmetric", "true")
    params = SimParams.from_preset(args.preset, **updates)
    schedule = SteppedSine(tuple(args.frequencies_hz), amplitude_n=args.amplitude_n,
                           settle_s=0.03, record_cycles=40)
    write_stepped_sine_bag(args.simulate_to, params, schedule,
                           sample_rate_hz=args.sample_rate_hz)
    return Path(args.simulate_to)


def _reference(data: Any, result: Any) -> dict[str, Any] | None:
    """Linearized reference when the bag holds the simulation parameters."""
    from fault_analyzer_node.identification_bag import IDENTIFICATION_KEY, SIM_PARAMS_KEY

    params_json = data.json_entry(SIM_PARAMS_KEY)
    if params_json is None:
        return None
    from rotor_sim_node.linearize import ExcitedJournal, reference_coefficients
    from rotor_sim_node.params import SimParams

    params = SimParams.from_flat_dict(params_json)
    target = (data.json_entry(IDENTIFICATION_KEY) or {}).get("target", "journals")
    journal = {"journals": ExcitedJournal.BOTH, "journal_left": ExcitedJournal.LEFT,
               "journal_right": ExcitedJournal.RIGHT}.get(str(target))
    if journal is None:
        return None
    ref = reference_coefficients(params, result.excitation_frequencies_hz, journal=journal)
    k_id, k_ref = result.stiffness_n_per_m, ref.stiffness_n_per_m
    out = ref.as_dict()
    out["stiffness_rel_error"] = ((k_id - k_ref) / abs(k_ref).max()).tolist()
    out["diagonal_stiffness_rel_error"] = [float(k_id[i, i] / k_ref[i, i] - 1) for i in (0, 1)]
    # bearing alone: identified minus what the rest of the linear model contributes
    out["bearing_stiffness_identified_n_per_m"] = (
        k_id - (k_ref - ref.bearing_stiffness_n_per_m)).tolist()
    return out


def _strict(value: Any) -> Any:
    """NaN/inf → None recursively, so ``--json`` is strict JSON."""
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _matrix(name: str, m: Any, unit: str) -> str:
    return (f"{name} ({unit}):\n  [[{m[0][0]: .5e}, {m[0][1]: .5e}],\n"
            f"   [{m[1][0]: .5e}, {m[1][1]: .5e}]]")


def _print_text(summary: dict[str, Any]) -> None:
    print(f"bag: {summary['bag']}")
    print(f"tests: {summary['n_tests']} at {', '.join(f'{f:.4g}' for f in summary['excitation_frequencies_hz'])} Hz; "  # noqa: E501
          f"mass {summary['mass_kg']:g} kg; method {summary['method']}")
    print(_matrix("K", summary["stiffness_n_per_m"], "N/m"))
    print(_matrix("B", summary["damping_n_s_per_m"], "N s/m"))
    print("eigenvalues s/2pi (Hz), damping ratio:")
    for (re, im), z in zip(summary["eigenvalues_hz"], summary["damping_ratios"], strict=True):
        print(f"  {re: .3f} {'+' if im >= 0 else '-'} {abs(im):.3f}i   zeta = {z:.4f}")
    print(f"stable: {'yes' if summary['stable'] else 'NO'}")
    print(f"condition number: {summary['condition_number']:.3g}; relative residual: "
          f"{summary['relative_residual']:.3g}")
    sc = summary["stiffness_scatter_n_per_m"]
    if not any(math.isnan(v) for row in sc for v in row):
        print(_matrix("K scatter across frequencies (std)", sc, "N/m"))
    ref = summary.get("linearized_reference")
    if ref:
        print(_matrix("K linearized reference at the journal", ref["stiffness_n_per_m"], "N/m"))
        print(_matrix("B linearized reference at the journal", ref["damping_n_s_per_m"],
                      "N s/m"))
        ex, ey = ref["diagonal_stiffness_rel_error"]
        print(f"identified vs linearized: Kxx {100 * ex:+.2f} %, Kyy {100 * ey:+.2f} %")
        print(_matrix("bearing alone, linearized (VC average)", ref["bearing_stiffness_n_per_m"],
                      "N/m"))
        print(_matrix("bearing alone, identified", ref["bearing_stiffness_identified_n_per_m"],
                      "N/m"))


def run(args: argparse.Namespace) -> int:
    """Identify (after simulating a bag with --simulate-to) and print the result."""
    from fault_analyzer_node.identification_bag import identify_bag, read_excitation_bag
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.apps.cli._output import new_output

    # --simulate-to: the bag this run creates is removed again if the run fails
    created = new_output(args.simulate_to) if args.simulate_to is not None \
        else contextlib.nullcontext()
    with created:
        bag = _simulate(args) if args.simulate_to is not None else Path(args.bag)
        with quiet_bag_warnings():
            data = read_excitation_bag(bag, force_topic=args.force_topic,
                                       displacement_topic=args.displacement_topic)
        result, _ = identify_bag(data, mass_kg=args.mass_kg,
                                 channels=tuple(args.channels) if args.channels else None,
                                 method=args.method, refine=not args.no_refine)
    summary = {"bag": str(bag), **result.as_dict(),
               "linearized_reference": _reference(data, result)}
    if args.json:
        print(json.dumps(_strict(summary), indent=2, allow_nan=False))
    else:
        _print_text(summary)
    return 0
