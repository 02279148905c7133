"""``rotorcm bags``: regenerate the curated example bags and their README table.

Each bag is a ``rotorcm simulate`` run of the JIS 6306 rotor at 1500 rpm with one injected
condition (the node's topics: displacement, velocity, keyphasor; the localized-defect bag
also carries an accelerometer topic). After writing, every bag is diagnosed with the
offline analyzer (``rotorcm analyze``) and the README table records the injected truth and
the diagnosis obtained, so the table is measured, never typed in.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

from rotorcm.errors import RotorcmError

HELP = "regenerate the example bags in bags/ (and bags/README.md)"
DESCRIPTION = __doc__

SPEED_HZ = 25.0
#: Welch segment of the offline diagnosis (s): 75 shaft turns, bin 0.013 f_s (docs/model.md §8
#: check 20)
WINDOW_S = 3.0
START_NS = 1_767_225_600_000_000_000  # 2026-01-01T00:00:00Z: reproducible stamps


@dataclass(frozen=True)
class Example:
    """One example bag: name, injected condition, expected top diagnosis."""

    name: str
    what: str
    truth: str
    overrides: dict[str, float]
    sample_rate_hz: float = 2500.0
    accelerometer: bool = False
    note: str = ""
    duration_s: float | None = None
    #: example bag diagnosed as the healthy VC baseline (``rotorcm analyze --baseline``)
    baseline: str = ""


CATALOG = (
    Example("healthy", "perfect bearing, balanced rotor (γ0 = 20 µm)", "healthy",
            {"eccentricity_m": 0.0}),
    Example("unbalance", "disc mass eccentricity 50 µm", "unbalance", {"eccentricity_m": 5e-5}),
    Example("clearance", "radial gap γ0 = 40 µm with 50 µm unbalance", "excessive_clearance",
            {"eccentricity_m": 5e-5, "radial_gap_m": 40e-6},
            note="two faults: the 50 µm unbalance is measured from the disc's force balance "
                 "(the bag carries its rotor model); the doubled gap is measured as the "
                 "journals' sink along the load against the `healthy` bag, `--baseline "
                 "bags/healthy` (excessive_clearance beside the unbalance; the journal probes, "
                 "`--journal-channels journal_l_x,journal_l_y,journal_r_x,journal_r_y`, "
                 "measure it without a baseline): from one spectrum a dominant 1X without "
                 "subharmonics or irregular motion is unbalance", baseline="healthy"),
    Example("inner_waviness", "inner-race waviness N = 9, Pmax 1 µm", "inner_race_waviness",
            {"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6, "inner_waviness_order": 9}),
    Example("outer_waviness", "outer-race waviness N = 7, Pmax 1 µm", "outer_race_waviness",
            {"eccentricity_m": 0.0, "outer_waviness_pmax_m": 1e-6, "outer_waviness_order": 7},
            note="outer-race waviness makes no new lines (docs/model.md §4.2): it is judged "
                 "from the VC harmonics of every channel against the `healthy` bag, `--baseline "
                 "bags/healthy` (without it: healthy)", baseline="healthy"),
    Example("ball_waviness", "one ball with waviness N = 2, Pmax 1 µm", "ball_waviness",
            {"eccentricity_m": 0.0, "ball_waviness_pmax_m": 1e-6, "ball_waviness_order": 2}),
    Example("outer_spall", "outer-race spall 5 µm deep in the load zone (+ accelerometer)",
            "outer_race_defect", {"eccentricity_m": 0.0, "outer_spall_depth_m": 5e-6},
            sample_rate_hz=5000.0, accelerometer=True, duration_s=4.0),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm bags``."""
    parser.add_argument("--out", default="bags", help="folder of the example bags (default bags)")
    parser.add_argument("--duration-s", type=float, default=5.0,
                        help="recorded seconds per bag (default 5: 125 shaft turns; the "
                             "accelerometer bag 4 s)")
    parser.add_argument("--only", nargs="*", default=None, help="names to regenerate")
    parser.add_argument("--force", action="store_true",
                        help="replace OUT/<name> and OUT/README.md even when they are not "
                             "example bags written by `rotorcm bags` (nothing else in OUT is "
                             "touched)")


#: first line of the README.md this command writes (one we may overwrite)
README_TITLE = "# Example bags"


def replace_refusal(out: Path, names: list[str]) -> str | None:
    """Why regenerating ``names`` into ``out`` would destroy data that is not ours.

    Regenerating deletes ``out/<name>`` and rewrites ``out/README.md``: each must be
    absent, or an example bag this command wrote (``rotorcm.sim_params`` in its
    custom_data, nothing but its files and ``expected.json``), or our README.
    """
    from rotorcm.apps.cli._output import replaceable_bag
    from rotorcm.bag.keys import SIM_PARAMS_KEY

    if out.exists() and not out.is_dir():
        return f"--out {out} is a file, not a folder"
    problems = [why for name in names
                if (why := replaceable_bag(out / name, marker=SIM_PARAMS_KEY,
                                           extra_files=("expected.json",)))]
    readme = out / "README.md"
    if readme.is_symlink() or readme.exists():
        try:
            first = readme.read_text(encoding="utf-8").partition("\n")[0].strip()
        except (OSError, UnicodeDecodeError):
            first = ""
        if readme.is_symlink() or first != README_TITLE:
            problems.append(f"{readme} is not the README this command writes")
    if not problems:
        return None
    return (f"refusing to replace data in {out}: {'; '.join(problems)}. Give a new or empty "
            "folder, or --force to replace these (nothing else in the folder is touched)")


def validate(args: argparse.Namespace) -> str | None:
    """Known names, positive duration; the bags and README.md to be replaced are ours
    (or --force)."""
    names = {e.name for e in CATALOG}
    unknown = set(args.only or ()) - names
    if unknown:
        return f"unknown example(s) {', '.join(sorted(unknown))}; valid: {', '.join(sorted(names))}"
    if not args.duration_s > 0:
        return f"--duration-s must be > 0, got {args.duration_s}"
    if not args.force:
        todo = [e.name for e in CATALOG if args.only is None or e.name in args.only]
        return replace_refusal(Path(args.out), todo)
    return None


def topic_of(example: Example) -> str:
    """Topic the condition is diagnosed from (acceleration envelope for localized defects)."""
    return "/vibration/acceleration" if example.accelerometer else "/vibration/displacement"


def diagnose(path: Path, example: Example) -> dict:
    """``rotorcm analyze BAG --json --topic TOPIC [--baseline BASELINE]`` of an example bag,
    as a dict (the baseline bag lies beside it).

    Raises
    ------
    RotorcmError
        ``rotorcm analyze`` exited with a non-zero status.
    """
    import contextlib
    import io

    from rotorcm.apps.cli.main import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        base = ["--baseline", str(path.parent / example.baseline)] if example.baseline else []
        rc = main(["analyze", str(path), "--json", "--topic", topic_of(example),
                   "--window-s", str(WINDOW_S), *base])
    if rc != 0:
        msg = f"rotorcm analyze failed on {path} (exit {rc})"
        raise RotorcmError(msg)
    return json.loads(buf.getvalue())


def _write_readme(out: Path, rows: list[tuple[Example, dict, float]], duration_s: float) -> None:
    lines = [
        README_TITLE,
        "",
        "rosbag2-layout MCAP bags of the JIS 6306 three-mass rotor at 1500 rpm (25 Hz), "
        f"{duration_s:g} s each after a 1 s transient, written by `rotorcm simulate` with the",
        "topics of `rotor_sim_node` (`/vibration/displacement`, `/vibration/velocity`, "
        "`/shaft/reference`; the spall bag adds `/vibration/acceleration` with 5 % sensor "
        "noise). Regenerate them all with",
        "",
        "    make bags            # = .venv/bin/rotorcm bags --out bags",
        "",
        "The diagnosis column is what the analyzer produced on the bag when it was written "
        f"(`rotorcm analyze BAG --topic TOPIC --window-s {WINDOW_S:g}`, with `--baseline` where "
        "a note says so), not a typed-in "
        "expectation; `expected.json` in each bag folder holds the full JSON diagnosis.",
        "",
        "| bag | injected condition | truth | diagnosis (top, confidence) | topic | size |",
        "|---|---|---|---|---|---|",
    ]
    for ex, diag, size in rows:
        top = diag["faults"][0] if diag["faults"] else None
        got = f"{top['type']} {top['confidence']:.2f}" if top else "healthy (no hypothesis)"
        mark = "" if (top["type"] if top else "healthy") == ex.truth else " ✗"
        lines.append(f"| `{ex.name}` | {ex.what} | {ex.truth} | {got}{mark} | "
                     f"`{topic_of(ex)}` | {size:.1f} MB |")
    notes = [f"- `{ex.name}`: {ex.note}" for ex, _, _ in rows if ex.note]
    if notes:
        lines += ["", "Notes:", *notes]
    (out / "README.md").write_text("\n".join(lines) + "\n", encoding="utf-8")


def run(args: argparse.Namespace) -> int:
    """Write every example bag, diagnose it, and write bags/README.md."""
    from rotor_sim_node.recording import record_simulation
    from rotorcm.apps.cli._output import remove_replaced

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for ex in CATALOG:
        path = out / ex.name
        if args.only is None or ex.name in args.only:
            remove_replaced(path)  # checked by validate (or --force)
            noise = None
            if ex.accelerometer:
                noise = 0.05 * 20.0  # 5 % of the ~20 m/s^2 journal acceleration RMS
            record_simulation(path, overrides={**ex.overrides, "shaft_speed_hz": SPEED_HZ},
                              duration_s=min(args.duration_s, ex.duration_s or args.duration_s),
                              discard_s=1.0,
                              sample_rate_hz=ex.sample_rate_hz, chunk_samples=500,
                              start_ns=START_NS, frame_id="jis6306_rotor", compression="zstd",
                              acceleration_noise_m_s2=noise, seed=1)
        if not path.exists():
            continue
        diag = diagnose(path, ex)
        size = sum(f.stat().st_size for f in path.iterdir()) / 1e6
        (path / "expected.json").write_text(json.dumps(
            {"truth": ex.truth, "diagnosis": diag}, indent=1), encoding="utf-8")
        rows.append((ex, diag, size))
        top = diag["faults"][0]["type"] if diag["faults"] else "healthy"
        print(f"{ex.name:16s} truth {ex.truth:22s} diagnosed {top:22s} {size:5.1f} MB")
    _write_readme(out, rows, args.duration_s)
    print(f"wrote {len(rows)} example bags and {out / 'README.md'}")
    return 0
