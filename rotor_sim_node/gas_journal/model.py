"""Streaming simulator of the rigid rotor in a gas journal bearing on an elastomer ring.

:class:`GasJournalModel` integrates docs/model.md §6.6 eq. (11) (rotor half mass, sleeve,
compressible film of :mod:`.film`) with the seed's Taylor step or RK4 and hands out chunks on the
same interface as :class:`rotor_sim_node.ball_rotor.BallBearingRotor`: ``advance(n) -> SimChunk``,
``reset()``, ``set_params()`` / ``update(**flat)`` continuing from the current state, and
:func:`rotor_sim_node.chunk.chunk_to_records` for the ``VibrationBlock`` / ``ShaftReference``
records. Channels: :data:`CHANNEL_NAMES` = rotor_x, rotor_y, sleeve_x, sleeve_y (m, m/s), in the
sleeve-housing frame of :mod:`.params` (+y along the static load by default).

One sample per time step: the sample rate is ``steps_per_revolution · ω/2π`` (or that divided
by an integer decimation). The keyphasor falls on τ = 2πn, i.e. every
``steps_per_revolution``-th step, so the Poincaré section is exact (no interpolation).

A state whose minimum film ``h/C_r`` reaches ``rub_film_ratio`` is rejected: ``advance`` raises
:class:`~rotor_sim_node.gas_journal.errors.RubError`, discards the chunk and leaves the model
at the state it had before the call (never a NaN run).

References
----------
.. [1] docs/model.md §6.6; Li et al., Shock and Vibration 2018, art. 8269384 (seed 000).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rotor_sim_node.chunk import SimChunk
from rotor_sim_node.gas_journal import _kernels as K
from rotor_sim_node.gas_journal.errors import FilmSolverError, RubError
from rotor_sim_node.gas_journal.film import FilmSolver
from rotor_sim_node.gas_journal.params import GasJournalParams, TimeScheme, UnbalanceConvention
from rotorcm.errors import ParameterError
from rotorcm.validation import check_int

__all__ = ["CHANNEL_NAMES", "Equilibrium", "GasJournalModel", "pack_params", "static_equilibrium"]

#: output channels (displacement / velocity), topic conventions of docs/TEAM.md
CHANNEL_NAMES: tuple[str, ...] = ("rotor_x", "rotor_y", "sleeve_x", "sleeve_y")
_TWO_PI = 2.0 * math.pi
_SCHEME_CODE = {TimeScheme.SEED_TAYLOR: 0, TimeScheme.RK4: 1, TimeScheme.VERLET: 2}


class Equilibrium(NamedTuple):
    """Static equilibrium (external load + speed, no unbalance), docs/model.md §6.6.

    Attributes
    ----------
    state : numpy.ndarray
        ``(x_s, y_s, x_b, y_b)`` rotor and sleeve centres (m).
    eccentricity_ratio : float
        ``|x_s − x_b|/C_r`` (-).
    attitude_angle_rad : float
        Angle between load and line of centres (rad).
    min_film_ratio : float
        Minimum h/C_r (-).
    pressure : numpy.ndarray
        Steady film pressure P = p/P_a on the grid (-).
    """

    state: np.ndarray
    eccentricity_ratio: float
    attitude_angle_rad: float
    min_film_ratio: float
    pressure: np.ndarray


def pack_params(params: GasJournalParams) -> np.ndarray:
    """Nondimensional parameter array of :func:`._kernels.integrate_jit` (layout ``I_*``)."""
    g = params.nondimensional()
    prm = np.zeros(K.N_PRM)
    prm[K.I_LAMBDA] = g["Lambda"]
    prm[K.I_MS] = g["M_s"]
    prm[K.I_MB] = g["M_b"]
    prm[K.I_K] = g["K"]
    prm[K.I_CX] = g["C"]
    prm[K.I_GAMMA] = g["gamma"]
    prm[K.I_RHO] = g["rho"]
    prm[K.I_FEX] = g["F_ex"]
    prm[K.I_FEY] = g["F_ey"]
    prm[K.I_FBX] = g["F_bx"]
    prm[K.I_FBY] = g["F_by"]
    co = params.unbalance_convention is UnbalanceConvention.CO_ROTATING
    prm[K.I_UXSIGN] = -1.0 if co else 1.0
    prm[K.I_DTAU] = params.dtau
    prm[K.I_SOR] = params.sor_factor
    prm[K.I_TOL] = params.sor_tolerance
    prm[K.I_RUB] = params.rub_film_ratio
    return prm


def static_equilibrium(params: GasJournalParams, *, film: FilmSolver | None = None,
                       tol: float = 1e-8, max_iter: int = 60) -> Equilibrium:
    """Static equilibrium of rotor and sleeve under the static load at speed (docs/model.md §6.6).

    Damped Newton iteration on ``F_g(X_j) = F_e`` (steady film, finite-difference Jacobian),
    then ``K X_b = F_g + F_b`` for the sleeve.

    Parameters
    ----------
    params : GasJournalParams
        Model parameters.
    film : FilmSolver, optional
        Solver on the grid of ``params`` (built if omitted).
    tol : float
        Force residual bound over P_a R L (-).
    max_iter : int
        Newton iteration limit.

    Returns
    -------
    Equilibrium

    Raises
    ------
    RubError
        The film cannot carry the load (the Newton iterate would bring the journal within
        ``rub_film_ratio`` of the bore).
    FilmSolverError
        A steady film solve failed, or Newton did not converge.
    """
    film = FilmSolver.from_params(params) if film is None else film
    g = params.nondimensional()
    fe = np.array([g["F_ex"], g["F_ey"]])
    load = float(np.hypot(*fe))
    ang = params.load_angle_rad
    xj = 0.05 * np.array([math.cos(ang), math.sin(ang)]) if load > 0 else np.zeros(2)
    p = None

    def solve(x: np.ndarray, p0: np.ndarray | None):
        hmin = 1.0 - float(np.hypot(*x)) - float(np.max(film.waviness))  # lower bound of H
        if hmin <= params.rub_film_ratio:
            raise RubError(0.0, hmin, params.rub_film_ratio)
        try:
            return film.steady(float(x[0]), float(x[1]), p0=p0, tol=1e-11, max_sweeps=20_000)
        except FilmSolverError as exc:
            msg = (f"static equilibrium: steady film at eccentricity {np.hypot(*x):.3f} failed "
                   f"({exc}); the static load may be too large for this bearing or grid")
            raise FilmSolverError(msg, exc.sweeps) from None

    sol = solve(xj, p)
    for _ in range(max_iter):
        res = np.array([sol.force_x, sol.force_y]) - fe
        if np.max(np.abs(res)) < tol:
            break
        d = 1e-5
        jac = np.empty((2, 2))
        for k in range(2):
            xp = xj.copy()
            xp[k] += d
            sp = solve(xp, sol.pressure)
            jac[:, k] = (np.array([sp.force_x, sp.force_y]) - fe - res) / d
        step = np.linalg.solve(jac, -res)
        big = float(np.hypot(*step))
        if big > 0.1:
            step *= 0.1 / big
        xj = xj + step
        sol = solve(xj, sol.pressure)
    else:
        raise FilmSolverError(f"static equilibrium: Newton not converged in {max_iter} "
                              "iterations", 0)
    kk = g["K"]
    xb = (np.array([sol.force_x, sol.force_y]) + np.array([g["F_bx"], g["F_by"]])) / kk
    xs = xb + xj
    cr = params.clearance_m
    state = cr * np.array([xs[0], xs[1], xb[0], xb[1]])
    ecc = float(np.hypot(*xj))
    att = sol.attitude_angle_rad(float(xj[0]), float(xj[1])) if ecc > 0 else math.pi / 2
    return Equilibrium(state, ecc, att, float(sol.thickness.min()), sol.pressure)


class GasJournalModel:
    """Rotor half mass in a gas journal bearing on an elastomer ring, chunk by chunk.

    Parameters
    ----------
    params : GasJournalParams
        Model parameters (changeable with :meth:`set_params` / :meth:`update`).
    sample_rate_hz : float, optional
        Output rate (Hz): the step rate ``steps_per_revolution·ω/2π`` (default) or that
        divided by an integer (then every d-th step is output).
    with_acceleration : bool
        Not provided by this model (must be False).
    with_forces : bool
        Also return the film force on the journal ``−f_g`` as ``bearing_force`` (2, n) (N).

    Raises
    ------
    ParameterError
        Sample rate not a step-rate divisor, or ``with_acceleration``.

    Examples
    --------
    >>> m = GasJournalModel(GasJournalParams(n_theta=24, n_eta=4, steps_per_revolution=50))
    >>> c = m.advance(100)
    >>> c.displacement.shape, c.keyphasor_s.size, c.channel_names[0]
    ((4, 100), 2, 'rotor_x')
    """

    def __init__(self, params: GasJournalParams, *, sample_rate_hz: float | None = None,
                 with_acceleration: bool = False, with_forces: bool = False) -> None:
        if with_acceleration:
            raise ParameterError("with_acceleration", with_acceleration,
                                 "False (the gas journal model outputs displacement/velocity)")
        self._with_forces = bool(with_forces)
        self._req_rate = sample_rate_hz
        self._params = self._check_params(params)
        self._decim = self._decimation(self._params)
        self.reset()

    # ---- configuration ---------------------------------------------------------------------
    @staticmethod
    def _check_params(params: GasJournalParams) -> GasJournalParams:
        if not isinstance(params, GasJournalParams):
            raise ParameterError("params", params, "a GasJournalParams instance")
        return params

    def _decimation(self, params: GasJournalParams) -> int:
        if self._req_rate is None:
            return 1
        step_rate = params.sample_rate_hz
        ratio = step_rate / float(self._req_rate)
        d = round(ratio)
        # relative tolerance: a rate typed to 7 significant digits (23873.25 for
        # 47746.4829.../2) is that divisor; the output rate is then exactly step_rate / d
        if d < 1 or abs(ratio - d) > 1e-6 * ratio:
            raise ParameterError("sample_rate_hz", self._req_rate,
                                 f"step rate {step_rate:.8g} Hz divided by an integer ≥ 1")
        return d

    def _build_film(self) -> None:
        prm = self._params
        self._film = FilmSolver.from_params(prm)
        self._w_eta = K.eta_weights(prm.n_eta)
        self._grid = (prm.n_theta, prm.n_eta, prm.circ_wave_number, prm.circ_wave_amplitude_m,
                      prm.axial_wave_amplitude_m, prm.axial_wavelength_effective_m,
                      prm.clearance_m, prm.radius_m, prm.length_to_diameter)

    def reset(self, *, state: np.ndarray | None = None) -> None:
        """Restart at sample 0 from static equilibrium (or from ``state``), zero velocities.

        Parameters
        ----------
        state : ndarray, optional
            ``(x_s, y_s, x_b, y_b, ẋ_s, ẏ_s, ẋ_b, ẏ_b)`` (m, m/s); the film starts from the
            steady pressure at that position.

        Raises
        ------
        ParameterError
            Wrong size or non-finite ``state``.
        RubError, FilmSolverError
            No film can carry the static load / the start state.
        """
        self._build_film()
        prm = self._params
        if state is None:
            eq = static_equilibrium(prm, film=self._film)
            self._equilibrium = eq
            z = np.concatenate([eq.state, np.zeros(4)])
            p = eq.pressure.copy()
        else:
            z = np.asarray(state, dtype=np.float64).reshape(-1)
            if z.size != 8 or not np.all(np.isfinite(z)):
                raise ParameterError("state", state, "8 finite values (m, m/s)")
            z = z.copy()
            cr = prm.clearance_m
            p = self._film.steady((z[0] - z[2]) / cr, (z[1] - z[3]) / cr).pressure
        self._y = self._nondim(z)  # nondimensional state (X over C_r, X' = dX/dτ)
        self._set_film(p)
        self._index = 0  # next sample
        self._step = 0  # steps within the current revolution (τ mod 2π = step·Δτ)
        self._rev = 0  # completed revolutions
        self._t = 0.0  # model time (s)

    def _set_film(self, pressure: np.ndarray) -> None:
        y = self._y
        self._p = np.ascontiguousarray(pressure, dtype=np.float64).copy()
        self._p_prev = self._p.copy()  # no history: the first warm start is P itself
        self._h = self._film.thickness(y[0] - y[2], y[1] - y[3])
        fx, fy = self._film.force(self._p)
        self._fg = np.array([fx, fy])

    def _nondim(self, z: np.ndarray) -> np.ndarray:
        cr = self._params.clearance_m
        w = self._params.speed_rad_s
        y = z / cr
        y[4:] /= w
        return y

    def _dim(self, y: np.ndarray) -> np.ndarray:
        cr = self._params.clearance_m
        w = self._params.speed_rad_s
        z = y * cr
        z[..., 4:] *= w
        return z

    @property
    def params(self) -> GasJournalParams:
        """Current parameters."""
        return self._params

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Output channel names."""
        return CHANNEL_NAMES

    @property
    def sample_rate_hz(self) -> float:
        """Output sample rate (Hz) at the current speed."""
        return self._params.sample_rate_hz / self._decim

    @property
    def sample_index(self) -> int:
        """Index of the next sample to be produced."""
        return self._index

    @property
    def time_s(self) -> float:
        """Model time of the next sample since the stream started (s)."""
        return self._t

    @property
    def shaft_angle_rad(self) -> float:
        """Current shaft angle τ mod 2π in [0, 2π) (rad)."""
        return self._step * self._params.dtau

    @property
    def state(self) -> np.ndarray:
        """Copy of the state ``(x_s, y_s, x_b, y_b, ẋ_s, ẏ_s, ẋ_b, ẏ_b)`` (m, m/s)."""
        return self._dim(self._y)

    @property
    def pressure(self) -> np.ndarray:
        """Copy of the current film pressure p/P_a on the grid (-)."""
        return self._p.copy()

    @property
    def equilibrium(self) -> Equilibrium | None:
        """Static equilibrium of the last :meth:`reset` (None after a reset from a state)."""
        return getattr(self, "_equilibrium", None)

    def set_params(self, params: GasJournalParams) -> None:
        """Replace the parameters; the motion continues from the current state.

        The SI state and shaft angle are kept (the angle is rounded to the new step grid);
        the film pressure is kept when the grid and geometry are unchanged, otherwise it
        restarts from the steady field at the current position.
        """
        params = self._check_params(params)
        decim = self._decimation(params)
        angle = self.shaft_angle_rad
        z = self.state
        old = self._params
        self._params = params
        if (old.clearance_m, old.speed_rad_s) != (params.clearance_m, params.speed_rad_s):
            self._y = self._nondim(z)  # same SI state in the new scales
        self._decim = decim
        grid_before = self._grid
        self._build_film()
        if self._grid == grid_before:
            p = self._p
        else:
            y = self._y
            p = self._film.steady(y[0] - y[2], y[1] - y[3]).pressure
        self._set_film(p)
        self._step = round(angle / params.dtau) % params.steps_per_revolution

    def update(self, **flat: object) -> None:
        """Change flat parameter keys (:meth:`GasJournalParams.with_updates`) and continue."""
        self.set_params(self._params.with_updates(**flat))

    # ---- integration -----------------------------------------------------------------------
    def _kernel_params(self, excitation: object | None) -> np.ndarray:
        """``pack_params`` plus the excitation slots (τ-based, issue 9 hook)."""
        prm = self._params
        kp = pack_params(prm)
        if excitation is not None:
            code, ax, ay, om, phase = excitation.kernel_params(self._t)  # type: ignore[attr-defined]
            nu = om / prm.speed_rad_s
            tau0 = (self._rev * prm.steps_per_revolution + self._step) * prm.dtau
            kp[K.I_EXC:K.I_EXC + 5] = (code, ax / prm.force_scale_n, ay / prm.force_scale_n,
                                       nu, phase - nu * tau0)
        return kp

    def advance(self, n_samples: int, *, excitation: object | None = None) -> SimChunk:
        """Integrate ``n_samples`` output samples and return them.

        Parameters
        ----------
        n_samples : int
            Samples per channel (≥ 0); the first is the current state.
        excitation : object, optional
            External harmonic force for this chunk, an object with
            ``kernel_params(chunk_start_s) -> [code, A_x (N), A_y (N), Ω (rad/s), phase]``
            (:class:`rotor_sim_node.excitation.HarmonicForce`; code 5 sleeve, 6 rotor);
            additive hook, issue 9.

        Returns
        -------
        SimChunk
            ``displacement`` / ``velocity`` (4, n) (m, m/s) on :data:`CHANNEL_NAMES`,
            ``keyphasor_s`` (s since stream start) and ``keyphasor_states`` (k, 8) at τ = 2πn,
            ``stats`` with ``steps``, ``film_sweeps``, ``min_film_ratio``.

        Raises
        ------
        ParameterError
            ``n_samples`` not a non-negative integer.
        RubError
            The minimum film reached ``rub_film_ratio``; the model is left unchanged.
        FilmSolverError
            A non-finite film or state (the model is left unchanged).
        """
        n = check_int("n_samples", n_samples, 0, 2**31 - 1)
        prm = self._params
        d = self._decim
        spr = prm.steps_per_revolution
        n_steps = n * d
        out = np.empty((n_steps, K.N_OUT))
        y = self._y.copy()
        fg = self._fg.copy()
        p = self._p.copy()
        p_prev = self._p_prev.copy()
        h = self._h.copy()
        status, done = (K.OK, 0)
        if n_steps > 0:
            status, done = K.integrate_jit(
                y, fg, p, p_prev, h, self._film.waviness, self._film.cos_t, self._film.sin_t,
                self._w_eta, self._kernel_params(excitation), prm.length_to_diameter,
                _SCHEME_CODE[prm.scheme], prm.max_sweeps,
                self._rev * spr + self._step, n_steps, out)
        dt = prm.dtau / prm.speed_rad_s
        if status != K.OK:
            t_fail = self._t + (done + 1) * dt
            if status == K.RUB:
                raise RubError(t_fail, float(out[done, 8]), prm.rub_film_ratio)
            raise FilmSolverError(f"non-finite film or state at t = {t_fail:.6g} s", 0)
        # samples: current state, then the states after steps d, 2d, ... (n − 1 of them)
        y0 = self._y
        states = np.empty((n, 8))
        if n > 0:
            states[0] = y0
            states[1:] = out[d - 1:n_steps - 1:d, :8]
        dim = self._dim(states)
        # keyphasor: samples whose step index within the revolution is 0
        step_idx = self._step + d * np.arange(n)
        kp_mask = (step_idx % spr) == 0
        kp_local = np.nonzero(kp_mask)[0]
        first_rev = self._rev + (0 if self._step == 0 else 1)
        forces = None
        if self._with_forces:
            ff = np.empty((n, 2))
            if n > 0:
                ff[0] = self._fg
                ff[1:] = out[d - 1:n_steps - 1:d, 9:11]
            forces = np.ascontiguousarray(-prm.force_scale_n * ff.T)
        t_samples = self._t + d * dt * np.arange(n)
        chunk = SimChunk(
            first_sample_index=self._index,
            sample_rate_hz=self.sample_rate_hz,
            shaft_speed_hz=prm.shaft_hz,
            displacement=np.ascontiguousarray(dim[:, :4].T),
            velocity=np.ascontiguousarray(dim[:, 4:].T),
            acceleration=None,
            bearing_force=forces,
            shaft_angle_rad=np.mod(step_idx * prm.dtau, _TWO_PI),
            keyphasor_s=t_samples[kp_local],
            first_revolution_index=first_rev,
            keyphasor_states=dim[kp_local],
            vc_s=np.empty(0),
            vc_states=np.empty((0, 8)),
            stats={"steps": int(n_steps),
                   "film_sweeps": int(out[:, 11].sum()) if n_steps else 0,
                   "min_film_ratio": float(out[:, 8].min()) if n_steps else float(self._h.min())},
            channel_names=CHANNEL_NAMES,
        )
        # commit
        if n_steps > 0:
            self._y = y
            self._p = p
            self._p_prev = p_prev
            self._h = h
            self._fg = fg
        total = self._step + n_steps
        self._rev += total // spr
        self._step = total % spr
        self._index += n
        self._t += n_steps * dt
        return chunk
