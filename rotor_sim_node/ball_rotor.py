"""Streaming simulator of the three-mass rotor on two rolling ball bearings (no rclpy).

:class:`BallBearingRotor` integrates docs/model.md eq. (6) with the numba Dormand–Prince 5(4) kernel
of :mod:`rotor_sim_node._kernels` and hands out chunks of sensor samples on an exact sample
grid. It continues from its current state on every :meth:`BallBearingRotor.advance`, so a node
can publish for hours; parameters (speed, fault sizes, ...) may change between calls and every
angle (shaft, cage, ball spin) stays continuous.

References
----------
.. [1] ``docs/model.md`` §1–2 (model), §5 (initial state, tolerances).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from rotor_sim_node import _kernels as K
from rotor_sim_node.chunk import SimChunk, SimulationError
from rotor_sim_node.params import BearingModel, BearingSide, ShaftLaw, SimParams
from rotorcm.errors import ParameterError
from rotorcm.validation import check_int, check_range

if TYPE_CHECKING:
    from rotor_sim_node.excitation import HarmonicForce

__all__ = [
    "CHANNEL_NAMES",
    "FORCE_CHANNEL_NAMES",
    "BallBearingRotor",
    "max_step_s",
    "pack_params",
    "simulate",
    "static_equilibrium",
]

#: displacement / velocity / acceleration channels (x horizontal, y vertical up)
CHANNEL_NAMES: tuple[str, ...] = ("disc_x", "disc_y", "journal_l_x", "journal_l_y",
                                  "journal_r_x", "journal_r_y")
#: bearing-force channels (force of each bearing on its journal)
FORCE_CHANNEL_NAMES: tuple[str, ...] = ("bearing_l_x", "bearing_l_y", "bearing_r_x",
                                        "bearing_r_y")
_TWO_PI = 2.0 * math.pi
_MAX_STEPS_PER_CHUNK = 50_000_000
_STATUS_TEXT = {
    K.STATUS_STEP_TOO_SMALL: "step size fell below the round-off limit",
    K.STATUS_NONFINITE: "state became non-finite",
    K.STATUS_MAX_STEPS: "step budget exhausted",
}


def max_step_s(params: SimParams) -> float:
    """Step limit (s): ``integrator.max_step_s`` or ``min(T_s/128, T_vc/40)`` (docs/model.md §5).

    At zero speed the limit is 1 ms (the adaptive control resolves the journal modes).
    """
    if params.integrator.max_step_s > 0.0:
        return params.integrator.max_step_s
    fs = params.speed.shaft_speed_hz
    if fs <= 0.0:
        return 1e-3
    fvc = params.bearing.n_balls * params.bearing.cage_ratio * fs
    return min(1.0 / (128.0 * fs), 1.0 / (40.0 * fvc))


def pack_params(params: SimParams, *, shaft_angle_rad: float = 0.0, cage_angle_rad: float = 0.0,
                spin_angle_rad: float = 0.0) -> np.ndarray:
    """Parameter array of the kernels (layout ``P_*`` / ``B_*`` of :mod:`._kernels`).

    Parameters
    ----------
    params : SimParams
        Model parameters.
    shaft_angle_rad, cage_angle_rad, spin_angle_rad : float
        Shaft angle, cage angle (ball 0) and ball spin angle relative to the cage at the
        chunk's local time 0 (rad).

    Returns
    -------
    ndarray of float64
    """
    r, b, f = params.rotor, params.bearing, params.faults
    nb = b.n_balls
    block = K.B_LEN_BASE + nb
    p = np.zeros(K.P_HEADER + 2 * block)
    omega = _TWO_PI * params.speed.shaft_speed_hz
    p[K.P_MD] = r.disc_mass_kg
    p[K.P_MB] = r.journal_mass_kg
    p[K.P_K1] = r.shaft_stiffness_n_per_m
    p[K.P_K3] = r.cubic_stiffness_n_per_m3
    p[K.P_CD] = r.disc_damping_n_s_per_m
    p[K.P_CB] = r.journal_damping_n_s_per_m
    p[K.P_G] = r.gravity_m_per_s2
    p[K.P_LAW] = 0.0 if r.shaft_law is ShaftLaw.ISOTROPIC else 1.0
    p[K.P_SYM] = 1.0 if r.symmetric else 0.0
    p[K.P_BMODEL] = 0.0 if r.bearing_model is BearingModel.HERTZ else 1.0
    p[K.P_KLIN] = r.linear_bearing_stiffness_n_per_m
    p[K.P_OMEGA] = omega
    p[K.P_UNB] = r.disc_mass_kg * params.unbalance.eccentricity_m * omega * omega
    p[K.P_CPHIU] = math.cos(params.unbalance.unbalance_phase_rad)
    p[K.P_SPHIU] = math.sin(params.unbalance.unbalance_phase_rad)
    p[K.P_SHAFT0] = shaft_angle_rad
    p[K.P_CAGE0] = cage_angle_rad
    p[K.P_SPIN0] = spin_angle_rad
    p[K.P_WC] = b.cage_ratio * omega
    p[K.P_WB] = b.ball_spin_ratio * omega
    p[K.P_OFF_L] = K.P_HEADER
    p[K.P_OFF_R] = K.P_HEADER + block
    step = _TWO_PI / nb
    if f.ball_waviness_all_balls:
        phases = np.random.default_rng(f.ball_waviness_seed).uniform(0.0, _TWO_PI, nb)
    else:
        phases = np.zeros(nb)
    for side, off in ((BearingSide.LEFT, K.P_HEADER), (BearingSide.RIGHT, K.P_HEADER + block)):
        faulty = f.faulty_bearing in (BearingSide.BOTH, side)
        o = off
        p[o + K.B_NB] = nb
        p[o + K.B_KB] = b.hertz_constant_n_per_m1_5
        p[o + K.B_GAP] = b.radial_gap_m
        p[o + K.B_CD] = math.cos(step)
        p[o + K.B_SD] = math.sin(step)
        p[o + K.B_ON] = f.outer_waviness_order
        p[o + K.B_OPHC] = math.cos(f.outer_waviness_phase_rad)
        p[o + K.B_OPHS] = math.sin(f.outer_waviness_phase_rad)
        p[o + K.B_OCD] = math.cos(f.outer_waviness_order * step)
        p[o + K.B_OSD] = math.sin(f.outer_waviness_order * step)
        p[o + K.B_IN] = f.inner_waviness_order
        p[o + K.B_IPHC] = math.cos(f.inner_waviness_phase_rad)
        p[o + K.B_IPHS] = math.sin(f.inner_waviness_phase_rad)
        p[o + K.B_ICD] = math.cos(f.inner_waviness_order * step)
        p[o + K.B_ISD] = math.sin(f.inner_waviness_order * step)
        p[o + K.B_IROT] = 1.0 if f.inner_waviness_rotates else 0.0
        p[o + K.B_BN] = f.ball_waviness_order
        p[o + K.B_BPH] = f.ball_waviness_phase_rad
        p[o + K.B_BALL_ALL] = 1.0 if f.ball_waviness_all_balls else 0.0
        p[o + K.B_OSCW] = math.cos(0.5 * f.outer_spall_width_rad)
        p[o + K.B_OSC] = math.cos(f.outer_spall_angle_rad)
        p[o + K.B_OSS] = math.sin(f.outer_spall_angle_rad)
        p[o + K.B_ISCW] = math.cos(0.5 * f.inner_spall_width_rad)
        p[o + K.B_ISPHC] = math.cos(f.inner_spall_angle_rad)
        p[o + K.B_ISPHS] = math.sin(f.inner_spall_angle_rad)
        p[o + K.B_BSCW] = math.cos(0.5 * f.ball_spall_width_rad)
        p[o + K.B_BSPH] = f.ball_spall_angle_rad
        p[o + K.B_PHASES:o + K.B_PHASES + nb] = phases
        if not faulty:
            continue
        p[o + K.B_OPM] = f.outer_waviness_pmax_m
        p[o + K.B_IPM] = f.inner_waviness_pmax_m
        p[o + K.B_P0] = f.outer_waviness_p0_m + f.inner_waviness_p0_m
        if f.ball_waviness_two_point:
            p[o + K.B_BP0] = 2.0 * f.ball_waviness_p0_m
            p[o + K.B_BPM] = f.ball_waviness_pmax_m * (1.0 + (-1.0) ** f.ball_waviness_order)
        else:
            p[o + K.B_BP0] = f.ball_waviness_p0_m
            p[o + K.B_BPM] = f.ball_waviness_pmax_m
        p[o + K.B_OSDEP] = f.outer_spall_depth_m
        p[o + K.B_ISDEP] = f.inner_spall_depth_m
        p[o + K.B_BSDEP] = f.ball_spall_depth_m
    inner_fault = any(p[o + K.B_IPM] != 0.0 or p[o + K.B_ISDEP] != 0.0
                      for o in (K.P_HEADER, K.P_HEADER + block))
    p[K.P_NEED_SHAFT] = 1.0 if (p[K.P_UNB] != 0.0 or inner_fault) else 0.0
    left = p[K.P_HEADER:K.P_HEADER + block]
    p[K.P_SAME] = 1.0 if np.array_equal(left, p[K.P_HEADER + block:]) else 0.0
    return p


def _n_dof(params: SimParams) -> int:
    return 4 if params.rotor.symmetric else 6


def _static_forces(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    n = q.size
    z = np.zeros(2 * n)
    z[:n] = q
    dz = np.empty(2 * n)
    K.rhs_jit(0.0, z, p, dz, np.empty(4))
    return dz[n:]


def static_equilibrium(params: SimParams, *, cage_angle_rad: float | None = None) -> np.ndarray:
    """Static equilibrium displacements under gravity (docs/model.md §5 initial state).

    Damped Newton iteration on the force balance at t = 0 with the unbalance and the
    velocities set to zero, started from ``y_b = −(γ0 + 5 μm)``, ``y_d = y_b − 6.3 μm``.
    Singular directions (a free horizontal direction when only the bottom ball carries load)
    are handled by least squares.

    Parameters
    ----------
    params : SimParams
        Model parameters.
    cage_angle_rad : float, optional
        Cage angle (ball 0) (rad); default ``params.rotor.cage_initial_angle_rad``.

    Returns
    -------
    ndarray
        Displacements ``[x_d, y_d, x_L, y_L, x_R, y_R]`` (or the 4-DOF form) (m).

    Raises
    ------
    SimulationError
        If Newton does not converge.
    """
    cage = params.rotor.cage_initial_angle_rad if cage_angle_rad is None else cage_angle_rad
    p = pack_params(params, cage_angle_rad=cage)
    p[K.P_UNB] = 0.0
    nd = _n_dof(params)
    masses = np.where(np.arange(nd) < 2, params.rotor.disc_mass_kg, params.rotor.journal_mass_kg)
    gap = params.bearing.radial_gap_m if params.rotor.bearing_model is BearingModel.HERTZ else 0.0
    q = np.zeros(nd)
    q[3::2] = -(gap + 5e-6)
    q[1] = q[3] - 6.3e-6
    weight = (masses.sum() * params.rotor.gravity_m_per_s2) or 1.0
    start = q.copy()
    q, f = _newton_static(start, p, masses, weight, relax_n_per_m=0.0)
    if f is None:
        return q
    # A dead zone: no ball touches in some direction at the start (e.g. the bottom ball
    # sits in a spall deeper than the start offset), so the Jacobian is singular there and
    # plain Newton wanders. A fictitious spring of RELAX_STIFFNESS_PER_N · weight in the
    # Newton matrix turns the step there into a step along the net force (gravity pulls
    # the rotor into contact) and leaves the root unchanged (it vanishes at f = 0).
    q, f = _newton_static(start, p, masses, weight,
                          relax_n_per_m=RELAX_STIFFNESS_PER_N * weight, iterations=600)
    if f is None:
        return q
    msg = (f"static equilibrium did not converge (residual {np.max(np.abs(f)):.3g} N); check "
           "masses, stiffnesses and the radial gap")
    raise SimulationError(msg)


#: Fictitious stiffness per newton of rotor weight (1/m) of the fallback Newton iteration
#: of :func:`static_equilibrium`: 1e4/m, i.e. 1.3e6 N/m for a 131 N rotor, two orders below
#: a loaded ball's Hertz stiffness (~1e8 N/m), so it barely slows convergence in contact.
RELAX_STIFFNESS_PER_N = 1e4


def _newton_static(q: np.ndarray, p: np.ndarray, masses: np.ndarray, weight: float, *,
                   relax_n_per_m: float, iterations: int = 200
                   ) -> tuple[np.ndarray, np.ndarray | None]:
    """Damped Newton on the static force balance (steps capped at 2 µm), with the
    Jacobian ``J − relax·I``; returns ``(q, None)`` on convergence, else ``(q, residual)``."""
    nd = q.size
    f = _static_forces(q, p) * masses
    for _ in range(iterations):
        f = _static_forces(q, p) * masses
        if np.max(np.abs(f)) < 1e-10 * weight:
            return q, None
        jac = np.empty((nd, nd))
        for i in range(nd):
            dq = np.zeros(nd)
            dq[i] = 1e-10
            jac[:, i] = (_static_forces(q + dq, p) * masses - _static_forces(q - dq, p)
                         * masses) / 2e-10
        jac -= relax_n_per_m * np.eye(nd)
        step = np.linalg.lstsq(jac, -f, rcond=1e-12)[0]
        big = np.max(np.abs(step))
        if big > 2e-6:
            step *= 2e-6 / big
        q = q + step
    return q, f


def _to_full(states: np.ndarray, symmetric: bool) -> np.ndarray:
    """Map (k, 8) symmetric states to the (k, 12) channel layout; (k, 12) passes through."""
    if not symmetric:
        return states
    q = states[:, [0, 1, 2, 3, 2, 3]]
    v = states[:, [4, 5, 6, 7, 6, 7]]
    return np.hstack([q, v])


class BallBearingRotor:
    """Three-mass rotor on two Hertz ball bearings, integrated chunk by chunk.

    Parameters
    ----------
    params : SimParams
        Model parameters (changeable later with :meth:`set_params` / :meth:`update`).
    sample_rate_hz : float
        Sensor sample rate (Hz), in (0, 1e7].
    with_acceleration : bool
        Also return accelerations from the RHS (one extra RHS evaluation per sample).
    with_forces : bool
        Also return bearing forces.

    Raises
    ------
    ParameterError
        Invalid sample rate.

    Examples
    --------
    >>> from rotor_sim_node.params import SimParams
    >>> rotor = BallBearingRotor(SimParams.from_preset("jis6306"), sample_rate_hz=2000.0)
    >>> chunk = rotor.advance(200)
    >>> chunk.displacement.shape, chunk.first_sample_index, rotor.sample_index
    ((6, 200), 0, 200)
    """

    def __init__(self, params: SimParams, *, sample_rate_hz: float,
                 with_acceleration: bool = False, with_forces: bool = False) -> None:
        self._fs = check_range("sample_rate_hz", sample_rate_hz, 0.0, 1e7, lo_open=True)
        self._with_acc = bool(with_acceleration)
        self._with_forces = bool(with_forces)
        self._params = self._check_params(params)
        self.reset()

    @staticmethod
    def _check_params(params: SimParams) -> SimParams:
        if not isinstance(params, SimParams):
            raise ParameterError("params", params, "a SimParams instance")
        return params

    # ---- state -----------------------------------------------------------------------------
    def reset(self, *, state: np.ndarray | None = None) -> None:
        """Restart the stream at sample 0 from static equilibrium (or from ``state``).

        Parameters
        ----------
        state : ndarray, optional
            Initial state ``[q, q̇]`` (m, m/s), 12 entries (8 for the symmetric model).

        Raises
        ------
        ParameterError
            Wrong size or non-finite ``state``.
        """
        n = 2 * _n_dof(self._params)
        if state is None:
            z = np.zeros(n)
            z[: n // 2] = static_equilibrium(self._params)
        else:
            z = np.asarray(state, dtype=np.float64).reshape(-1)
            if z.size != n or not np.all(np.isfinite(z)):
                raise ParameterError("state", state, f"{n} finite values (m, m/s)")
            z = z.copy()
        self._z = z
        self._index = 0
        self._shaft = 0.0
        self._cage = self._params.rotor.cage_initial_angle_rad % _TWO_PI
        self._spin = 0.0
        self._next_rev = 0
        self._vc_phase = 0.0  # cage angle (mod pitch) at which the T_vc section is taken
        self._h = 0.0
        self._rng = np.random.default_rng(self._params.sensor.noise_seed)

    @property
    def params(self) -> SimParams:
        """Current parameters."""
        return self._params

    @property
    def sample_rate_hz(self) -> float:
        """Sensor sample rate (Hz)."""
        return self._fs

    @property
    def sample_index(self) -> int:
        """Index of the next sample to be produced."""
        return self._index

    @property
    def time_s(self) -> float:
        """Model time of the next sample since the stream started (s)."""
        return self._index / self._fs

    @property
    def shaft_angle_rad(self) -> float:
        """Current shaft angle in [0, 2π) (rad)."""
        return self._shaft

    @property
    def state(self) -> np.ndarray:
        """Copy of the current state ``[q, q̇]`` (m, m/s)."""
        return self._z.copy()

    def set_state(self, state: np.ndarray) -> None:
        """Continue from ``state`` ``[q, q̇]`` (m, m/s) at the current time and angles.

        Unlike :meth:`reset`, the sample index, the shaft, cage and spin angles and the
        section phases are kept: e.g. a perturbed copy of a run advanced in lockstep with it
        (the largest Lyapunov exponent by renormalization). The step size restarts.

        Raises
        ------
        ParameterError
            Wrong size or non-finite ``state``.
        """
        z = np.asarray(state, dtype=np.float64).reshape(-1)
        if z.size != self._z.size or not np.all(np.isfinite(z)):
            raise ParameterError("state", state, f"{self._z.size} finite values (m, m/s)")
        self._z = z.copy()
        self._h = 0.0

    def set_params(self, params: SimParams) -> None:
        """Replace the parameters; the motion continues from the current state and angles.

        Switching between the 6-DOF and the symmetric 4-DOF model maps the state (journal
        states averaged / duplicated).
        """
        params = self._check_params(params)
        old_sym, new_sym = self._params.rotor.symmetric, params.rotor.symmetric
        if old_sym and not new_sym:
            z = self._z
            self._z = np.concatenate([z[:4], z[2:4], z[4:8], z[6:8]])
        elif new_sym and not old_sym:
            z = self._z
            self._z = np.concatenate([z[:2], 0.5 * (z[2:4] + z[4:6]), z[6:8],
                                      0.5 * (z[8:10] + z[10:12])])
        if params.bearing.n_balls != self._params.bearing.n_balls:
            self._vc_phase = 0.0
        self._params = params
        self._h = 0.0

    def update(self, **flat: object) -> None:
        """Change flat parameter keys (see :meth:`SimParams.with_updates`) and continue."""
        self.set_params(self._params.with_updates(**flat))

    # ---- integration -----------------------------------------------------------------------
    def _event_times(self, duration: float) -> tuple[np.ndarray, np.ndarray]:
        """Keyphasor and T_vc instants (local time) in [0, duration)."""
        prm = self._params
        omega = _TWO_PI * prm.speed.shaft_speed_hz
        if omega <= 0.0:
            return np.empty(0), np.empty(0)
        first = 0.0 if self._shaft == 0.0 else (_TWO_PI - self._shaft) / omega
        kp = first + np.arange(max(0, math.ceil((duration - first) * omega / _TWO_PI) + 1)) \
            * (_TWO_PI / omega)
        kp = kp[kp < duration]
        pitch = _TWO_PI / prm.bearing.n_balls
        wc = prm.bearing.cage_ratio * omega
        rel = (self._cage - self._vc_phase) % pitch
        first = 0.0 if rel == 0.0 else (pitch - rel) / wc
        vc = first + np.arange(max(0, math.ceil((duration - first) * wc / pitch) + 1)) \
            * (pitch / wc)
        vc = vc[vc < duration]
        return kp, vc

    def advance(self, n_samples: int, *,
                excitation: HarmonicForce | None = None) -> SimChunk:
        """Integrate ``n_samples / sample_rate_hz`` seconds and return the samples.

        Parameters
        ----------
        n_samples : int
            Number of samples per channel (≥ 0).
        excitation : object, optional
            External harmonic force for this chunk: an object with
            ``kernel_params(chunk_start_s) -> ndarray (5,)``, e.g.
            :class:`rotor_sim_node.excitation.HarmonicForce` (additive hook, issue 9).

        Returns
        -------
        SimChunk
            Samples ``first_sample_index … first_sample_index + n_samples − 1``.

        Raises
        ------
        ParameterError
            ``n_samples`` not a non-negative integer.
        SimulationError
            The integrator failed (the model state is left unchanged).
        """
        n = check_int("n_samples", n_samples, 0, 2**31 - 1)
        prm = self._params
        sym = prm.rotor.symmetric
        nz = self._z.size
        duration = n / self._fs
        kp, vc = self._event_times(duration)
        events = np.concatenate([kp, vc])
        order = np.argsort(events, kind="stable")
        out_s = np.empty((n, nz))
        out_acc = np.empty((n, nz // 2)) if self._with_acc else np.empty((0, 0))
        out_fb = np.empty((n, 4)) if self._with_forces else np.empty((0, 0))
        out_ev = np.empty((events.size, nz))
        info = np.zeros(4)
        z = self._z.copy()
        if n > 0:
            p = pack_params(prm, shaft_angle_rad=self._shaft, cage_angle_rad=self._cage,
                            spin_angle_rad=self._spin)
            if excitation is not None:
                p[K.P_EXC:K.P_EXC + K.N_EXC] = excitation.kernel_params(self.time_s)
            half = nz // 2
            atol = np.concatenate([np.full(half, prm.integrator.atol_m),
                                   np.full(half, prm.integrator.atol_m_per_s)])
            status = K.dp5_chunk_jit(z, p, duration, self._h, prm.integrator.rtol, atol,
                                     max_step_s(prm), _MAX_STEPS_PER_CHUNK, n, 1.0 / self._fs,
                                     events[order], out_s, out_acc, out_fb, out_ev, info)
            if status != K.STATUS_OK:
                msg = (f"integration failed at t = {self.time_s:.6f} s (+ chunk of {duration:g} "
                       f"s): {_STATUS_TEXT.get(status, status)}; try a smaller max_step_s or "
                       "tolerance, or check the parameters")
                raise SimulationError(msg)
        ev_states = np.empty_like(out_ev)
        ev_states[order] = out_ev
        full = _to_full(out_s, sym)
        disp = np.ascontiguousarray(full[:, :6].T)
        vel = np.ascontiguousarray(full[:, 6:].T)
        sens = prm.sensor
        if sens.noise_displacement_m > 0.0:
            disp += sens.noise_displacement_m * self._rng.standard_normal((n, 6)).T
        if sens.noise_velocity_m_per_s > 0.0:
            vel += sens.noise_velocity_m_per_s * self._rng.standard_normal((n, 6)).T
        acc = None
        if self._with_acc:
            acc = out_acc[:, [0, 1, 2, 3, 2, 3]] if sym else out_acc
            acc = np.ascontiguousarray(acc.T)
            if sens.noise_acceleration_m_per_s2 > 0.0:
                acc += sens.noise_acceleration_m_per_s2 * self._rng.standard_normal((n, 6)).T
        forces = np.ascontiguousarray(out_fb.T) if self._with_forces else None
        omega = _TWO_PI * prm.speed.shaft_speed_hz
        t0 = self.time_s
        local = np.arange(n) / self._fs
        chunk = SimChunk(
            first_sample_index=self._index,
            sample_rate_hz=self._fs,
            shaft_speed_hz=prm.speed.shaft_speed_hz,
            displacement=disp,
            velocity=vel,
            acceleration=acc,
            bearing_force=forces,
            shaft_angle_rad=np.mod(self._shaft + omega * local, _TWO_PI),
            keyphasor_s=t0 + kp,
            first_revolution_index=self._next_rev,
            keyphasor_states=_to_full(ev_states[: kp.size], sym),
            vc_s=t0 + vc,
            vc_states=_to_full(ev_states[kp.size:], sym),
            stats={"steps": int(info[1]), "rejected": int(info[2]),
                   "rhs_evaluations": int(info[3])},
            channel_names=CHANNEL_NAMES,
        )
        # commit the new state and angles
        self._z = z
        self._h = float(info[0]) if n > 0 else self._h
        self._index += n
        self._next_rev += kp.size
        self._shaft = (self._shaft + omega * duration) % _TWO_PI
        self._cage = (self._cage + prm.bearing.cage_ratio * omega * duration) % _TWO_PI
        self._spin = (self._spin + prm.bearing.ball_spin_ratio * omega * duration) % _TWO_PI
        return chunk


def simulate(params: SimParams, duration_s: float, sample_rate_hz: float, discard_s: float = 0.0,
             *, with_acceleration: bool = False, with_forces: bool = False) -> SimChunk:
    """Batch run: discard a transient, then return ``duration_s`` of samples in one chunk.

    Parameters
    ----------
    params : SimParams
        Model parameters.
    duration_s : float
        Kept duration (s), > 0.
    sample_rate_hz : float
        Sample rate (Hz).
    discard_s : float
        Transient discarded first (s), ≥ 0 (docs/model.md §5 suggests ≥ 200 revolutions and 1 s).
    with_acceleration, with_forces : bool
        See :class:`BallBearingRotor`.

    Returns
    -------
    SimChunk
        The kept samples; ``first_sample_index`` counts the discarded samples.

    Raises
    ------
    ParameterError
        Invalid durations or sample rate.
    SimulationError
        The integrator failed.
    """
    check_range("duration_s", duration_s, 0.0, 1e6, lo_open=True)
    check_range("discard_s", discard_s, 0.0, 1e6)
    rotor = BallBearingRotor(params, sample_rate_hz=sample_rate_hz,
                             with_acceleration=with_acceleration, with_forces=with_forces)
    n_discard = round(discard_s * rotor.sample_rate_hz)
    block = 1 << 16
    while n_discard > 0:
        step = min(block, n_discard)
        rotor.advance(step)
        n_discard -= step
    return rotor.advance(max(1, round(duration_s * rotor.sample_rate_hz)))
