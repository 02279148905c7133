"""Motion-type benchmark on the gas journal bearing rotor (docs/model.md §6).

The gas rotor's motion varies with the half rotor mass (period-1 up to ≈ 0.19 kg on a flat
bore, a half-frequency whirl beyond; circumferential waviness moves the loss of periodicity
to ≈ 0.75 kg, docs/model.md §6.8), the speed and the unbalance. :func:`draw_gas_scenarios`
draws them; :func:`run_gas_scenario` simulates from the static equilibrium, discards 600
revolutions (the seed's transient, docs/model.md §6.8), keeps a reference run of at least
:data:`~rotorcm.apps.study.motion_accuracy.REF_TURNS` turns and the analyzer windows, and
classifies it: exact return of the model's section states ``[x, y, ẋ/ω, ẏ/ω]`` (rotor and
sleeve), else the two-frequency line set of ``f_s`` and the whirl (the strongest line off
the shaft harmonics) — a perturbed twin is not run, the film pressure being part of the
state. The analyzer gets the displacement record with the drawn sensor noise in the fluid-
film mode (``AnalyzerConfig.fluid_film``), as ``rotorcm analyze`` runs on a gas bag.

The film is solved on a 40 × 8 grid (≥ 8 points per wave for N ≤ 5; the tests' coarse
grid) instead of 72 × 16: 3× faster, the same kind of dynamics (benchmark truth and call
see the same model).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from rotorcm.apps.study.motion_accuracy import REF_TURNS, MotionOutcome, analyzer_windows
from rotorcm.apps.study.motion_truth import classify_reference, line_set_fraction

__all__ = ["GasScenario", "draw_gas_scenarios", "run_gas_scenario", "whirl_frequency"]

#: film grid of the benchmark runs (N_θ, N_η)
GRID = (40, 8)
#: transient discarded (revolutions), the seed's 600
TRANSIENT_REVS = 600


@dataclass(frozen=True)
class GasScenario:
    """One drawn gas rotor (SI units).

    Attributes
    ----------
    index : int
    speed_rad_s : float
        Shaft speed (rad/s).
    mass_kg : float
        Half rotor mass (kg).
    unbalance_m : float
        Unbalance eccentricity (m).
    wave_number : int
        Circumferential bore waves (0 = flat).
    wave_amplitude_m : float
        Their amplitude (m).
    noise_frac : float
        Sensor noise, fraction of each channel's RMS.
    seed : int
        Seed of the sensor noise.
    """

    index: int
    speed_rad_s: float
    mass_kg: float
    unbalance_m: float
    wave_number: int
    wave_amplitude_m: float
    noise_frac: float
    seed: int

    @property
    def faults(self) -> tuple[str, ...]:
        """No fault types (the draw varies the machine)."""
        return ()

    def describe(self) -> str:
        """One line for the disagreement list."""
        wave = (f", bore N = {self.wave_number} A {self.wave_amplitude_m * 1e6:.2f} µm"
                if self.wave_number else ", flat bore")
        return (f"#{self.index} gas journal at {self.speed_rad_s * 60 / (2 * math.pi):.0f} rpm,"
                f" m_s {self.mass_kg:.3f} kg, e {self.unbalance_m * 1e6:.2f} µm{wave}, "
                f"noise {100 * self.noise_frac:.1f} %")

    def params(self):
        """The model's ``GasJournalParams``."""
        from rotor_sim_node.gas_journal.params import GasJournalParams

        return GasJournalParams(n_theta=GRID[0], n_eta=GRID[1], speed_rad_s=self.speed_rad_s,
                                half_rotor_mass_kg=self.mass_kg, unbalance_m=self.unbalance_m,
                                circ_wave_number=self.wave_number,
                                circ_wave_amplitude_m=self.wave_amplitude_m)


def draw_gas_scenarios(seed: int, n: int) -> list[GasScenario]:
    """``n`` gas rotors from ``np.random.default_rng((seed, 6))``: speed 1000–2000 rad/s,
    half rotor mass 0.12–1.2 kg and unbalance 0.05–0.5 µm log-uniform, half of the bores
    wavy (N = 5, 0.5–3 µm), noise 0–5 % of RMS."""
    rng = np.random.default_rng((seed, 6))
    out = []
    for i in range(n):
        speed = float(1000.0 * 2.0 ** rng.uniform())
        mass = float(0.12 * 10.0 ** rng.uniform())
        unb = float(0.05e-6 * 10.0 ** rng.uniform())
        wavy = bool(rng.uniform() < 0.5)
        amp = float(rng.uniform(0.5e-6, 3e-6)) if wavy else 0.0
        out.append(GasScenario(i, speed, mass, unb, 5 if wavy else 0, amp,
                               float(rng.uniform(0.0, 0.05)), int(rng.integers(2**31 - 1))))
    return out


def whirl_frequency(x: np.ndarray, sample_rate_hz: float, shaft_hz: float) -> float | None:
    """Frequency (Hz) of the strongest line off the shaft harmonics (±4 bins of a
    Blackman–Harris spectrum summed over channels, below 4 f_s), None when that power is
    nil. The second generator of a whirling rotor's line set."""
    from scipy.signal import get_window

    a = np.asarray(x, dtype=np.float64).reshape(-1, np.shape(x)[-1])
    win = get_window("blackmanharris", a.shape[1], fftbins=False)
    p = np.sum(np.abs(np.fft.rfft((a - a.mean(axis=1, keepdims=True)) * win, axis=1)) ** 2,
               axis=0)
    df = sample_rate_hz / a.shape[1]
    f = np.arange(p.size) * df
    order = f / shaft_hz
    off = (np.abs(order - np.round(order)) * shaft_hz > 4 * df) & (f > 4 * df) \
        & (f < 4 * shaft_hz)
    if not np.any(off) or float(p[off].max()) <= 1e-12 * float(p.sum()):
        return None
    return float(f[off][int(np.argmax(p[off]))])


def run_gas_scenario(sc: GasScenario, *, n_windows: int = 2, ref_turns: int = REF_TURNS,
                     window_s: float | None = None) -> MotionOutcome:
    """Simulate, classify the truth and take the analyzer's calls (never raises)."""
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from rotor_sim_node.chunk import chunk_to_records
    from rotor_sim_node.gas_journal.model import GasJournalModel
    from rotorcm.bearings import load_preset

    t0 = time.perf_counter()
    out = MotionOutcome(sc)  # type: ignore[arg-type]
    try:
        prm = sc.params()
        default_s, segment_s = analyzer_windows()
        w_s = default_s if window_s is None else float(window_s)
        f_s = prm.shaft_hz
        model = GasJournalModel(prm, sample_rate_hz=prm.sample_rate_hz / 2)
        fs = model.sample_rate_hz
        spr = prm.steps_per_revolution // 2
        done = 0
        while done < TRANSIENT_REVS:
            k = min(50, TRANSIENT_REVS - done)
            model.advance(k * spr)
            done += k
        n_keep = max(round(ref_turns / f_s * fs), n_windows * round(w_s * fs))
        chunk = model.advance(n_keep)
        omega = prm.speed_rad_s
        w = np.concatenate([np.ones(4), np.full(4, 1.0 / omega)])
        scale = float(np.sqrt(np.sum(np.var(chunk.displacement, axis=1))
                              + np.sum(np.var(chunk.velocity / omega, axis=1))))
        f_w = whirl_frequency(chunk.displacement, fs, f_s)
        frac = (1.0 if f_w is None else
                line_set_fraction(chunk.displacement, fs, (f_s, f_w), fmax_hz=6 * f_s))
        out.truth = classify_reference([chunk.keyphasor_states * w], max(scale, 1e-300),
                                       line_fraction=frac)
        if f_w is not None:
            out.truth.indicators["whirl_ratio"] = f_w / f_s
        out.turns = chunk.n_samples / fs * f_s
        cfg = AnalyzerConfig(window_s=min(segment_s, w_s), fluid_film=True)
        bearing = load_preset("jis6306")  # ignored in the fluid-film mode
        rng = np.random.default_rng(sc.seed)
        n = round(w_s * fs)
        for i in range(n_windows):
            sl = slice(i * n, (i + 1) * n)
            t_a = (chunk.first_sample_index + i * n) / fs
            t_b = (chunk.first_sample_index + (i + 1) * n) / fs
            kp = (chunk.keyphasor_s >= t_a) & (chunk.keyphasor_s < t_b)
            win = dataclasses.replace(
                chunk, first_sample_index=chunk.first_sample_index + i * n,
                displacement=chunk.displacement[:, sl], velocity=chunk.velocity[:, sl],
                shaft_angle_rad=chunk.shaft_angle_rad[sl], keyphasor_s=chunk.keyphasor_s[kp],
                keyphasor_states=chunk.keyphasor_states[kp], bearing_force=None)
            disp, _, shaft = chunk_to_records(win, start_ns=0)
            x = np.asarray(disp.samples, dtype=np.float64)
            sigma = sc.noise_frac * np.std(x, axis=1, keepdims=True)
            block = dataclasses.replace(disp, samples=x + sigma * rng.standard_normal(x.shape))
            out.calls.append(analyze(block, bearing=bearing, shaft=shaft,
                                     config=cfg).motion.label)
    except Exception as exc:  # a benchmark records every failure (rubs, film failures)
        out.error = f"{type(exc).__name__}: {exc}"
    out.wall_s = time.perf_counter() - t0
    return out
