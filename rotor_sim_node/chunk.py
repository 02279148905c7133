"""What every simulator model hands out (no rclpy): :class:`SimChunk`, :class:`SimulationError`.

Both models (:class:`rotor_sim_node.ball_rotor.BallBearingRotor` and
:class:`rotor_sim_node.gas_journal.model.GasJournalModel`) return a :class:`SimChunk` from
``advance(n)`` and raise :class:`SimulationError` when the integration cannot continue, so
the node, the recorder and the CLI treat them alike and neither model imports the other.
:func:`chunk_to_records` turns a chunk into the core records that are published and recorded.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from rotorcm.errors import RotorcmError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

__all__ = ["Section", "SimChunk", "SimulationError", "chunk_to_records"]


class SimulationError(RotorcmError):
    """The integrator could not continue (diverging state, step size underflow, gas-film rub)."""


class Section(enum.Enum):
    """Poincaré section instants of a simulated run (docs/model.md §5), the one section enum.

    ``Section("shaft")`` and ``Section("vc")`` (the spellings of ``rotorcm sweep --section``)
    are accepted for KEYPHASOR and CAGE.
    """

    #: chosen from the forcing: keyphasor when it holds the shaft frequency, else cage
    AUTO = "auto"
    #: once per shaft turn (keyphasor instants, T_s)
    KEYPHASOR = "keyphasor"
    #: once per ball pitch of the cage (T_vc; ball-bearing model only)
    CAGE = "cage"

    @classmethod
    def _missing_(cls, value: object) -> Section | None:
        return {"shaft": cls.KEYPHASOR, "vc": cls.CAGE}.get(value) if isinstance(
            value, str) else None

    def states(self, chunk: SimChunk) -> np.ndarray:
        """The chunk's states at this section's instants, shape (k, 2 n_channels).

        Raises
        ------
        ValueError
            For AUTO, which must be resolved to KEYPHASOR or CAGE first.
        """
        if self is Section.AUTO:
            msg = "Section.AUTO names no instants; resolve it to KEYPHASOR or CAGE first"
            raise ValueError(msg)
        return np.asarray(chunk.vc_states if self is Section.CAGE else chunk.keyphasor_states)


@dataclass(frozen=True)
class SimChunk:
    """Output of one ``advance(n)`` call of a simulator model (SI units).

    Attributes
    ----------
    first_sample_index : int
        Running index of the first sample since the stream started.
    sample_rate_hz : float
        Sample rate (Hz).
    shaft_speed_hz : float
        Shaft speed during the chunk (Hz).
    displacement, velocity : ndarray, shape (n_channels, n)
        Channels ``channel_names`` (m, m/s); sensor noise included.
    acceleration : ndarray, shape (n_channels, n) or None
        From the right-hand side at the samples (m/s²), with the sensor's
        ``noise_acceleration_m_per_s2``; None when the model was not asked for it.
    bearing_force : ndarray, shape (n_forces, n) or None
        Force of each bearing on its journal (N), e.g.
        :data:`rotor_sim_node.ball_rotor.FORCE_CHANNEL_NAMES`.
    shaft_angle_rad : ndarray, shape (n,)
        Shaft angle at the samples, wrapped to [0, 2π) (rad).
    keyphasor_s : ndarray
        Instants (s since stream start) when the shaft angle passes 2πn, in the chunk.
    first_revolution_index : int
        Revolution number n of ``keyphasor_s[0]``.
    keyphasor_states : ndarray, shape (len(keyphasor_s), 2 n_channels)
        Noise-free state ``[q, q̇]`` (``channel_names`` order) at the keyphasor instants,
        interpolated by dense output (the once-per-turn Poincaré section).
    vc_s : ndarray
        Instants when the cage has advanced by a whole ball pitch 2π/Nb (period T_vc);
        empty for a model without rolling elements.
    vc_states : ndarray, shape (len(vc_s), 2 n_channels)
        States at ``vc_s`` (the T_vc Poincaré section).
    stats : dict
        Integrator statistics, e.g. ``steps``, ``rejected``, ``rhs_evaluations``.
    channel_names : tuple of str
        Names of the displacement / velocity rows, e.g.
        :data:`rotor_sim_node.ball_rotor.CHANNEL_NAMES`.
    """

    first_sample_index: int
    sample_rate_hz: float
    shaft_speed_hz: float
    displacement: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)
    acceleration: np.ndarray | None = field(repr=False)
    bearing_force: np.ndarray | None = field(repr=False)
    shaft_angle_rad: np.ndarray = field(repr=False)
    keyphasor_s: np.ndarray = field(repr=False)
    first_revolution_index: int
    keyphasor_states: np.ndarray = field(repr=False)
    vc_s: np.ndarray = field(repr=False)
    vc_states: np.ndarray = field(repr=False)
    stats: dict[str, float]
    channel_names: tuple[str, ...]

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return int(self.displacement.shape[1])

    @property
    def start_time_s(self) -> float:
        """Time of the first sample since the stream started (s)."""
        return self.first_sample_index / self.sample_rate_hz

    @property
    def times_s(self) -> np.ndarray:
        """Sample instants since the stream started (s)."""
        return (self.first_sample_index + np.arange(self.n_samples)) / self.sample_rate_hz

    def channel(self, name: str) -> np.ndarray:
        """Displacement of channel ``name`` (m)."""
        return self.displacement[self.channel_names.index(name)]


def chunk_to_records(chunk: SimChunk, *, start_ns: int = 0, frame_id: str = "rotor",
                     shaft_frame_id: str = "shaft",
                     ) -> tuple[VibrationBlock, VibrationBlock, ShaftReference]:
    """Displacement and velocity :class:`VibrationBlock` and the :class:`ShaftReference`.

    Parameters
    ----------
    chunk : SimChunk
        Simulator output.
    start_ns : int
        Clock time of stream sample 0 (ns); sample k is at ``start_ns + k/fs``.
    frame_id, shaft_frame_id : str
        Frame ids of the vibration blocks and of the shaft reference.

    Returns
    -------
    displacement, velocity : VibrationBlock
    shaft : ShaftReference
    """
    stamp = int(start_ns) + round(chunk.first_sample_index * 1e9 / chunk.sample_rate_hz)
    blocks = tuple(
        VibrationBlock(stamp_ns=stamp, frame_id=frame_id, quantity=qty, unit=qty.si_unit,
                       sample_rate_hz=chunk.sample_rate_hz,
                       first_sample_index=chunk.first_sample_index,
                       channel_names=chunk.channel_names, samples=data)
        for qty, data in ((Quantity.DISPLACEMENT, chunk.displacement),
                          (Quantity.VELOCITY, chunk.velocity)))
    start_angle = float(chunk.shaft_angle_rad[0]) if chunk.n_samples else 0.0
    shaft = ShaftReference(
        stamp_ns=stamp, frame_id=shaft_frame_id,
        keyphasor_ns=int(start_ns) + np.round(chunk.keyphasor_s * 1e9).astype(np.int64),
        first_revolution_index=chunk.first_revolution_index,
        shaft_speed_hz=chunk.shaft_speed_hz, shaft_angle_rad=start_angle,
        interval_s=chunk.n_samples / chunk.sample_rate_hz)
    return blocks[0], blocks[1], shaft
