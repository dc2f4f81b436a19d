"""The batched evaluation engine: screens and responses of many type assignments at once.

One object per layout (design space and mount positions). ``screen`` gives the natural
frequencies, the static state and every constraint flag of a batch of designs; ``responses``
and ``floor_responses`` their objectives over the running speeds; ``robust_screen`` and
``feasible_share`` the same under stiffness tolerance. ``solve`` (search), ``sweep`` (rows)
and the tolerance study all call it; nothing else computes these quantities.

A design is one candidate index per mount group (``DesignSpace.mount_indices`` maps it to one
per mount). Frequency-dependent types are handled as ``analyze`` handles them: every natural
frequency at its own frequency, responses by direct solves with the table values at each
speed.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.build import build_study
from ..analysis.speed import RunningCase, case_displacement, case_figures, running_cases
from . import inertia
from .candidates import CandidateTables, per_mount
from .condensed import condensed_layout
from .layout import WhitenedLayout
from .modes import natural_modes, worst_decoupling
from .responses import ResponseKernel
from .statics import StaticState, static_state

if TYPE_CHECKING:
    from ..optimize.space import DesignSpace
    from .tolerance import RobustCheck

__all__ = ["SPEED_POINTS", "BatchEvaluator", "Evaluation", "RunningResponses"]

SPEED_POINTS = 101  # DESIGN §5: the objective's grid over speed_range


@dataclass(frozen=True)
class Evaluation:
    """Screen of a batch of D designs.

    Attributes
    ----------
    frequency_hz : numpy.ndarray or None
        Natural frequencies, ascending, (D, n) [Hz] (each at its own frequency where a mount
        is frequency-dependent); None from ``screen(..., frequencies=False)``.
    load : numpy.ndarray
        Static load along each mount's load axis, compression positive, (D, m) [N].
    compression : numpy.ndarray
        Static compression of each mount, (D, m) [m].
    tilt_rad : numpy.ndarray
        Largest static rotation about a horizontal axis of a body on mounts, (D,) [rad].
    isolation_ok : numpy.ndarray
        No natural frequency inside the forbidden window, (D,).
    load_ok, deflection_ok, tilt_ok : numpy.ndarray
        The static constraints, (D,).
    isolation_ratio : numpy.ndarray or None
        speed_range[0] / highest natural frequency below it (nan if none), (D,) [-]; None
        with ``frequency_hz``.
    decoupling : numpy.ndarray
        Smallest dominant kinetic-energy share of the suspension modes (nan unless asked for
        by ``min_decoupling`` or the ``decoupling`` objective), (D,) [-].
    decoupling_ok : numpy.ndarray
        ``min_decoupling`` met, (D,).
    choice : numpy.ndarray or None
        Per-mount candidate indices, (D, m).
    stiffness : numpy.ndarray or None
        Dynamic stiffness of each mount at the operating point, (D, m, 6) [N/m, N m/rad].
    scale : numpy.ndarray or None
        Stiffness factor per design and mount the screen used, (D, m) [-].
    unjudged : numpy.ndarray or None
        Designs whose static point was not found to the residual bound (``StaticState``'s
        ``unsettled``), (D,): their flags are not verified, so they are neither feasible nor
        proven infeasible; a search that meets one cannot claim optimality.
    free_count : numpy.ndarray or None
        Free motions of each design (``StaticState``'s), (D,), for
        :meth:`BatchEvaluator.with_frequencies`.
    """

    frequency_hz: np.ndarray | None
    load: np.ndarray
    compression: np.ndarray
    tilt_rad: np.ndarray
    isolation_ok: np.ndarray
    load_ok: np.ndarray
    deflection_ok: np.ndarray
    tilt_ok: np.ndarray
    isolation_ratio: np.ndarray | None
    decoupling: np.ndarray | None = None
    decoupling_ok: np.ndarray | None = None
    choice: np.ndarray | None = None
    stiffness: np.ndarray | None = None
    scale: np.ndarray | None = None
    unjudged: np.ndarray | None = None
    free_count: np.ndarray | None = None

    @property
    def feasible(self) -> np.ndarray:
        """All constraints met and verified (not ``unjudged``), (D,)."""
        ok = self.isolation_ok & self.load_ok & self.deflection_ok & self.tilt_ok
        if self.unjudged is not None:
            ok = ok & ~self.unjudged
        return ok if self.decoupling_ok is None else ok & self.decoupling_ok

    def take(self, rows: np.ndarray) -> Evaluation:
        """The screen of some of the designs (indices or a boolean mask)."""
        values = {
            f.name: None if getattr(self, f.name) is None else getattr(self, f.name)[rows]
            for f in fields(self)
        }
        return Evaluation(**values)


@dataclass(frozen=True)
class RunningResponses:
    """Objectives over every operating range, order and excitation, per design (D,).

    Attributes
    ----------
    transmissibility : numpy.ndarray
        Largest |Σ_s f_s| / A over the forces and unbalances [-] (nan without them).
    displacement : numpy.ndarray
        Largest |u(point)| for the excitations' amplitudes [m] (nan without a point).
    floor_force : numpy.ndarray
        Largest total floor force over a cycle, max_t |Re(Σ_s f_s e^{iωt})| [N].
    """

    transmissibility: np.ndarray
    displacement: np.ndarray
    floor_force: np.ndarray


@dataclass(frozen=True)
class _RangeLoads:
    """The running cases of one forcing range (one order, so one frequency grid)."""

    cases: tuple[RunningCase, ...]
    omega: np.ndarray
    loads_hat: np.ndarray


def _largest(values: np.ndarray) -> np.ndarray:
    """Max over the last axis ignoring nan (nan where every value is nan), without warnings."""
    top = np.where(np.isfinite(values), values, -np.inf).max(axis=-1)
    return np.where(np.isfinite(top), top, np.nan)


class BatchEvaluator:
    """Evaluate type assignments of a design space with the mounts at given positions.

    Parameters
    ----------
    space : DesignSpace
        The design space.
    positions : dict, optional
        Mount name → position [m]; default: the positions as written.

    Attributes
    ----------
    space, study, model : DesignSpace, Study, Model
        The design space and the study/model of the design as written at these positions.
    layout : WhitenedLayout
        Whitened bases and load vectors.
    candidates : CandidateTables
        Catalogue values of every candidate.
    kernel : ResponseKernel
        The response methods.
    speed_omega : numpy.ndarray or None
        The 101 running speeds of the objective, (101,) [rad/s].
    """

    def __init__(self, space: DesignSpace, positions: dict[str, np.ndarray] | None = None):
        self.space = space
        problem = space.problem
        study = build_study(problem, positions=positions)
        self.forcing_ranges = study.forcing_ranges
        self.running = self._range_loads(study)
        # Constant forces at order 1 over one range: the fast kernels over ``speed_omega``.
        # Anything else (unbalance, torque, amplitude table, another order, several ranges)
        # goes through the running cases, as ``analyze`` does; the searches then see no single
        # speed range (their one-window bounds would misread several windows).
        self.constant_forces = not study.beyond_constant_forces
        if not self.constant_forces:
            study = replace(study, speed_range_hz=None)
        self.study = study
        self.model = study.model
        design = problem.design
        point = None
        if design.point is not None:
            body = [b.name for b in self.model.bodies].index(design.point_body)
            point = (body, np.asarray(design.point, float))
        self.layout = WhitenedLayout(study, point)
        self.mount_elements = self.layout.mount_elements
        self.mass = self.layout.mass
        self.candidates = CandidateTables(space)
        self.kernel = ResponseKernel(self.layout, self.candidates)
        self._running_loads = [
            _RangeLoads(cases, omega, self.layout.unit_loads([c.excitation for c in cases]))
            for cases, omega in self.running
        ]
        speed = study.speed_range_hz
        self.speed_omega = (
            None if speed is None else 2 * np.pi * np.linspace(speed[0], speed[1], SPEED_POINTS)
        )
        # Names the search reads (kept for its code; see CandidateTables and WhitenedLayout).
        self._k = self.candidates.k
        self._curves = self.candidates.curves
        self._range = self.candidates.load_range
        self._ratio = self.candidates.dynamic_ratio
        self._gravity = self.layout.gravity

    @staticmethod
    def _range_loads(study) -> list[tuple[tuple[RunningCase, ...], np.ndarray]]:
        """The study's running cases grouped by forcing range, with its grid [rad/s]."""
        groups: dict[int, list[RunningCase]] = {}
        for case in running_cases(study):
            groups.setdefault(study.forcing_ranges.index(case.forcing), []).append(case)
        return [(tuple(cases), cases[0].omega) for cases in groups.values()]

    @property
    def isolation_windows(self) -> list[tuple[float, float]]:
        """Forbidden natural-frequency windows [f_lo/r, f_hi·r], one per forcing range [Hz]."""
        r = self.study.isolation_ratio
        return [
            (f.frequency_range_hz[0] / r, f.frequency_range_hz[1] * r) for f in self.forcing_ranges
        ]

    # -- properties of the space ---------------------------------------------------------------
    @property
    def has_tables(self) -> bool:
        """Some candidate is frequency-dependent."""
        return bool(self.candidates.tables)

    @property
    def exact_corners(self) -> bool:
        """Whether the all-soft and all-stiff tolerance corners bound every natural frequency.

        True without curve types and when every frequency table's stiffness is non-decreasing
        in frequency. Proof: the frequency of mode r is the limit of ω ← h_a(ω) =
        √λ_r(C(ω; a)) from ω₀(a) = √λ_r(C(a)) (a the per-mount stiffness factors). By the
        Loewner order h_a(ω) and ω₀(a) are non-decreasing in every a_s, and with
        non-decreasing tables h_a is non-decreasing in ω; by induction the k-th iterate is then
        non-decreasing in a (x ≤ x' ⇒ h_a(x) ≤ h_a(x') ≤ h_a'(x') for a ≤ a'), so is its limit,
        and so are the sorted frequencies. A decreasing table breaks the step h_a(x) ≤
        h_a(x'): then the tolerance box is sampled (scenario set), as for curve types.
        """
        if self.candidates.curves:
            return False
        return all(
            bool(np.all(np.diff(t.stiffness, axis=0) >= 0)) for t in self.candidates.tables.values()
        )

    def stiffness_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per mount and candidate, bounds on its dynamic stiffness, each (m, T, 6).

        See :meth:`CandidateTables.stiffness_bounds`. Every natural frequency of a design with
        stiffness between lower and upper (per mount) satisfies
        λ_r(C(lower)) ≤ ω_r² ≤ λ_r(C(upper)) (Loewner order); for a frequency-dependent mount
        ω_r² is λ_r of C(k(ω)) at the last step of the own-frequency iteration, with k(ω)
        inside the table's range, so the same holds for every table.
        """
        weight = -self.layout.gravity.sum() if self.layout.gravity.size else 0.0
        return self.candidates.stiffness_bounds(weight)

    def _stiffness(self, k: np.ndarray, whitened: bool) -> np.ndarray:
        """C (or Ĉ) of a batch from per-mount local values k (D, m, 6)."""
        return self.layout.stiffness(k, whitened)

    # -- static state ----------------------------------------------------------------------------
    def operating_point(
        self, group_choice: np.ndarray, scale: np.ndarray | None = None
    ) -> StaticState:
        """Static state and operating-point stiffness of a batch (see :func:`static_state`)."""
        choice = self.space.mount_indices(np.atleast_2d(group_choice))
        return static_state(self.layout, self.candidates, choice, scale)

    # -- screen ----------------------------------------------------------------------------------
    def screen(
        self,
        group_choice: np.ndarray,
        scale: np.ndarray | None = None,
        *,
        frequencies: bool = True,
    ) -> Evaluation:
        """Frequencies, static state and constraint flags of a batch of assignments.

        Parameters
        ----------
        group_choice : numpy.ndarray
            Per-group candidate indices, (D, n_groups).
        scale : numpy.ndarray, optional
            Stiffness factor per design and mount (rubber tolerance), (D, m) or (m,).
        frequencies : bool
            Compute every design's natural frequencies and isolation ratio. With False the
            isolation verdict comes from Sylvester's law of inertia where it is proven
            (:mod:`mountopt.batch.inertia`; the same verdict as from the eigenvalues), the
            eigenvalues only for the rest, and ``frequency_hz`` and ``isolation_ratio`` are
            None (decoupling, frequency tables and stiff joints, whose frequencies are
            refined by :mod:`mountopt.batch.condensed`, still take the eigen-solve).
        """
        design = self.space.problem.design
        choice = self.space.mount_indices(np.atleast_2d(group_choice))
        factor = (
            np.ones(choice.shape)
            if scale is None
            else np.broadcast_to(np.asarray(scale, float), choice.shape)
        )
        state = static_state(self.layout, self.candidates, choice, factor)
        wants_shapes = design.min_decoupling is not None or design.objective == "decoupling"
        # With stiff joints the frequencies are refined by the condensed iteration, whose
        # values the inertia proof (made against the whole model's eigvalsh) does not cover.
        if (
            frequencies
            or wants_shapes
            or not inertia.available
            or condensed_layout(self.layout) is not None
        ):
            freq, decoupling = self._frequencies(
                choice, state.stiffness, state.free_count, factor, wants_shapes
            )
            iso_ok, ratio = self._isolation(freq)
            if not frequencies:
                freq = ratio = None  # as documented, whichever way the verdict was found
        else:
            iso_ok = self._isolation_verdict(choice, state, factor)
            freq = ratio = None
            decoupling = np.full(len(choice), np.nan)
        limits = per_mount(self.candidates.load_range, choice)  # (D, m, 2)
        load_ok = np.all((state.load >= limits[..., 0]) & (state.load <= limits[..., 1]), axis=1)
        ones = np.ones(len(choice), dtype=bool)
        deflection_ok = ones
        if design.max_static_deflection is not None:
            deflection_ok = np.all(state.compression <= design.max_static_deflection, axis=1)
        tilt = np.zeros(len(choice))
        for rows in self.layout.tilt_rows:
            if rows:
                tilt = np.maximum(tilt, np.linalg.norm(state.coordinates[:, rows], axis=1))
        tilt_ok = ones if design.max_tilt is None else tilt <= design.max_tilt
        decoupling_ok = ones
        if design.min_decoupling is not None:
            decoupling_ok = decoupling >= design.min_decoupling
        return Evaluation(
            freq,
            state.load,
            state.compression,
            tilt,
            iso_ok,
            load_ok,
            deflection_ok,
            tilt_ok,
            ratio,
            decoupling,
            decoupling_ok,
            choice,
            state.stiffness,
            factor,
            state.unsettled,
            state.free_count,
        )

    @property
    def proves_isolation(self) -> bool:
        """``screen(frequencies=False)`` takes the isolation verdict from Sylvester's inertia
        (no decoupling asked for, numba available, no stiff joints to condense)."""
        design = self.space.problem.design
        wants_shapes = design.min_decoupling is not None or design.objective == "decoupling"
        return inertia.available and not wants_shapes and condensed_layout(self.layout) is None

    def with_frequencies(self, screen: Evaluation, rows: np.ndarray) -> Evaluation:
        """A screen of ``screen(..., frequencies=False)`` with ``frequency_hz`` and
        ``isolation_ratio`` computed for ``rows`` (indices) and nan for the other designs,
        from the screen's own static state (nothing is solved again)."""
        n = self.layout.n
        freq = np.full((len(screen.load), n), np.nan)
        ratio = np.full(len(screen.load), np.nan)
        if len(rows):
            freq[rows], _ = self._frequencies(
                screen.choice[rows],
                screen.stiffness[rows],
                screen.free_count[rows],
                screen.scale[rows],
                False,
            )
            ratio[rows] = self._isolation(freq[rows])[1]
        return replace(screen, frequency_hz=freq, isolation_ratio=ratio)

    def _frequencies(
        self,
        choice: np.ndarray,
        stiffness: np.ndarray,
        free_count: np.ndarray,
        factor: np.ndarray,
        wants_shapes: bool,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Natural frequencies (D, n) [Hz] and worst decoupling (D,) (nan unless asked for),
        from the operating stiffness (D, m, 6) and the free-motion counts (D,)."""
        omega2, shapes = natural_modes(
            self.layout, self.candidates, choice, stiffness, factor, wants_shapes, free_count
        )
        decoupling = (
            worst_decoupling(self.layout, shapes) if wants_shapes else np.full(len(choice), np.nan)
        )
        freq = np.sqrt(np.clip(omega2, 0.0, None)) / (2 * np.pi)
        # Free motions (found from the structure) are exactly 0 Hz: the lowest k of each design.
        freq[np.arange(freq.shape[1])[None, :] < free_count[:, None]] = 0.0
        return freq, decoupling

    def _isolation_verdict(
        self, choice: np.ndarray, state: StaticState, factor: np.ndarray
    ) -> np.ndarray:
        """The isolation flag of each design, by inertia where proven, else by eigenvalues.

        Designs with a frequency-dependent mount (frequencies at their own frequency) and
        those whose count :func:`mountopt.batch.inertia.isolation_by_inertia` cannot prove
        take :meth:`_frequencies`, so every flag is the one the eigenvalues give.
        """
        iso_ok = np.ones(len(choice), dtype=bool)
        plain = ~self.candidates.has_table(choice).any(axis=1)
        rows = np.flatnonzero(plain)
        ok, proven = inertia.isolation_by_inertia(
            self.layout.stiffness(state.stiffness[rows]), self.isolation_windows
        )
        iso_ok[rows] = ok
        rest = np.flatnonzero(~plain)
        rest = np.union1d(rest, rows[~proven])
        if rest.size:
            freq, _ = self._frequencies(
                choice[rest], state.stiffness[rest], state.free_count[rest], factor[rest], False
            )
            iso_ok[rest] = self._isolation(freq)[0]
        return iso_ok

    def _isolation(self, freq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Isolation flag and ratio of each design from its natural frequencies [Hz]."""
        iso_ok = np.ones(len(freq), dtype=bool)
        ratio = np.full(len(freq), np.nan)
        for forcing, (lo, hi) in zip(self.forcing_ranges, self.isolation_windows, strict=True):
            iso_ok &= ~np.any((freq >= lo) & (freq <= hi), axis=1)
            low = forcing.frequency_range_hz[0]
            below = np.where((freq > 0) & (freq < low), freq, -np.inf).max(axis=1)
            ratio = np.fmin(
                ratio, np.where(np.isfinite(below), low / np.where(below > 0, below, 1), np.nan)
            )
        return iso_ok, ratio

    # -- objectives ------------------------------------------------------------------------------
    def _state(self, group_choice, screen) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-mount choice, operating stiffness and scale of a batch (from a screen if given)."""
        if screen is not None and screen.choice is not None:
            return screen.choice, screen.stiffness, screen.scale
        choice = self.space.mount_indices(np.atleast_2d(group_choice))
        state = static_state(self.layout, self.candidates, choice)
        return choice, state.stiffness, np.ones(choice.shape)

    def transmissibility(self, group_choice: np.ndarray, chunk: int | None = None) -> np.ndarray:
        """DESIGN §5 objective: max over excitations and 101 speeds of |Σ_s f_s| / amplitude."""
        return self.responses(group_choice, chunk)[0]

    def responses(
        self,
        group_choice: np.ndarray | None = None,
        chunk: int | None = None,
        *,
        screen: Evaluation | None = None,
        method: str = "auto",
        speeds: np.ndarray | None = None,
        profile: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Floor-force ratio T and displacement of the design point over the running speeds.

        T = max over excitations and the 101 speeds ``numpy.linspace(speed_range)`` of
        |Σ_s f_s| / amplitude (DESIGN §5); the displacement is the max of |u(point)|, the
        Euclidean norm of the complex displacement of ``design.point`` (nan without a point).
        Both are nan without a speed range or excitations.

        Parameters
        ----------
        group_choice : numpy.ndarray, optional
            Per-group candidate indices, (D, n_groups); not needed with ``screen``.
        chunk : int, optional
            Designs per batched step (default: sized to a few MB of work arrays).
        screen : Evaluation, optional
            A screen of these designs: its operating point and scale are reused.
        method : {"auto", "modal", "direct"}
            For designs without frequency-dependent mounts (those always take the direct
            solve with table values); see :class:`ResponseKernel`.
        speeds : numpy.ndarray, optional
            Indices into the 101 speeds: the maximum over that subset only (a lower bound of
            the full objective, for a search).
        profile : bool
            Return the values at every speed (max over the excitations only), each (D, F);
            only with constant forces (``constant_forces``).

        Returns
        -------
        tuple of numpy.ndarray
            T [-] and displacement [m], each (D,) (or (D, F) with ``profile``).
        """
        if profile and not self.constant_forces:
            raise ValueError("a speed profile needs constant forces over one speed range")
        if not self.constant_forces:
            running = self.running_responses(group_choice, chunk, screen=screen, speeds=speeds)
            return running.transmissibility, running.displacement
        choice, k, factor = self._state(group_choice, screen)
        count = len(choice)
        omega = np.zeros(0) if self.speed_omega is None else self.speed_omega
        omega = omega if speeds is None else omega[np.asarray(speeds)]
        shape = (count, len(omega)) if profile else (count,)
        force = np.full(shape, np.nan)
        disp = np.full(shape, np.nan)
        if self.speed_omega is None or len(self.layout.amplitudes) == 0 or count == 0:
            return force, disp
        axes = 2 if profile else (1, 2)
        chosen = self.kernel.method_for(method)
        b = per_mount(self.candidates.b, choice)
        eta = per_mount(self.candidates.eta, choice)
        tabled = self.candidates.has_table(choice).any(axis=1)
        for rows, is_tabled in ((np.flatnonzero(~tabled), False), (np.flatnonzero(tabled), True)):
            step = chunk or self.kernel._batch(len(omega), "direct" if is_tabled else chosen)
            for start in range(0, len(rows), step):
                sl = rows[start : start + step]
                if is_tabled:
                    z = self.kernel.mount_coefficients(
                        choice[sl], k[sl], b[sl], eta[sl], factor[sl], omega
                    )
                    f, u = self.kernel.tabled(z, omega)
                else:
                    f, u = self.kernel.responses(k[sl], b[sl], eta[sl], omega, chosen)
                force[sl] = f.max(axis=axes)
                if u is not None:
                    disp[sl] = u.max(axis=axes)
        return force, disp

    def floor_force(
        self,
        group_choice: np.ndarray | None = None,
        chunk: int | None = None,
        *,
        screen: Evaluation | None = None,
    ) -> np.ndarray:
        """The ``floor_force`` objective: the largest total floor force [N], (D,).

        See :meth:`running_responses`; nan without operating ranges or excitations.
        """
        return self.running_responses(group_choice, chunk, screen=screen).floor_force

    def running_responses(
        self,
        group_choice: np.ndarray | None = None,
        chunk: int | None = None,
        *,
        screen: Evaluation | None = None,
        speeds: np.ndarray | None = None,
    ) -> RunningResponses:
        """Responses over every operation, order and excitation, exactly as ``analyze``.

        Each excitation acting in a range at its order is solved at ω = 2π·order·speed on
        the range's 101 speeds (:func:`mountopt.analysis.speed.running_cases`), its complex
        unit load (a rotating unbalance's two components in quadrature) through direct
        solves with every mount's dynamic stiffness at ω (frequency tables included), and
        read by :func:`mountopt.analysis.speed.case_figures`, as ``analyze`` reads it.

        Parameters
        ----------
        group_choice, chunk, screen
            As for :meth:`responses`.
        speeds : numpy.ndarray, optional
            Indices into each range's 101 speeds: maxima over that subset only (lower bounds).
        """
        choice, k, factor = self._state(group_choice, screen)
        count = len(choice)
        out = [np.full(count, np.nan) for _ in range(3)]  # T, displacement, floor force
        b = per_mount(self.candidates.b, choice)
        eta = per_mount(self.candidates.eta, choice)
        pick = slice(None) if speeds is None else np.asarray(speeds)
        for group in self._running_loads:
            omega = group.omega[pick]
            step = chunk or self.kernel.running_batch(len(omega), len(group.cases))
            for start in range(0, count, step):
                sl = slice(start, start + step)
                total, motion = self.kernel.running_vectors(
                    choice[sl], k[sl], b[sl], eta[sl], factor[sl], omega, group.loads_hat
                )
                for e, case in enumerate(group.cases):
                    if speeds is not None:
                        case = replace(
                            case,
                            speed_hz=case.speed_hz[pick],
                            omega=omega,
                            amplitude=case.amplitude[pick],
                        )
                    _accumulate(out, sl, case, total[:, :, e], motion, e)
        return RunningResponses(*out)

    # -- passive isolation -----------------------------------------------------------------------
    def floor_grid(self, case) -> np.ndarray:
        """Frequencies [Hz] over which a floor excitation is judged (see
        :meth:`mountopt.analysis.build.FloorCase.judging_grid`, ``objective_band`` included)."""
        band = (self.study.frequency_hz[0], self.study.frequency_hz[-1])
        return case.judging_grid(band, SPEED_POINTS, self.space.problem.design.objective_band)

    def floor_responses(
        self,
        group_choice: np.ndarray | None = None,
        chunk: int = 16,
        *,
        screen: Evaluation | None = None,
        points: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Motion of the design point under the floor excitations (passive isolation).

        ``points``: indices into each excitation's judging grid (:meth:`floor_grid`); the
        maxima over that subset only (lower bounds of the full values, for a search).

        Returns
        -------
        tuple of numpy.ndarray
            Per design (D,): the largest motion transmissibility |u(point)| / |u_f| [-] and
            the largest displacement amplitude |u(point)| [m] (the floor's amplitude times the
            transmissibility) over the floor excitations and their grids; nan without floor
            excitations or a design point.
        """
        choice, k, factor = self._state(group_choice, screen)
        ratio = np.full(len(choice), np.nan)
        motion = np.full(len(choice), np.nan)
        cases = self.study.floor_excitations
        if not cases or self.layout.point_hat is None:
            return ratio, motion
        ratio[:] = 0.0
        motion[:] = 0.0
        b = per_mount(self.candidates.b, choice)
        eta = per_mount(self.candidates.eta, choice)
        for case in cases:
            freq = self.floor_grid(case)
            if points is not None:
                freq = freq[np.asarray(points)]
            omega = 2 * np.pi * freq
            floor = case.displacement(freq)
            for start in range(0, len(choice), chunk):
                sl = slice(start, start + chunk)
                z = self.kernel.mount_coefficients(
                    choice[sl], k[sl], b[sl], eta[sl], factor[sl], omega
                )
                u = self.kernel.floor_motion(case, z, omega)  # (d, F) per unit floor motion
                ratio[sl] = np.maximum(ratio[sl], u.max(axis=1))
                absolute = np.where(np.isfinite(floor), u * np.nan_to_num(floor), 0.0)
                motion[sl] = np.maximum(motion[sl], absolute.max(axis=1))
        return ratio, motion

    def floor_band_warnings(self, group_choice: np.ndarray) -> list[str]:
        """Warnings for one design whose floor-motion maximum sits at its grid's lower end.

        Under a constant floor velocity or acceleration the floor displacement grows as 1/Ω
        or 1/Ω² towards 0 Hz, where the machine simply follows the floor: the largest motion
        is then the lowest grid frequency's, the same for every design, and says nothing of
        the isolation. ``design.objective_band`` moves the band away from it; once it is
        given, the band is the user's choice and no warning is raised.

        Parameters
        ----------
        group_choice : numpy.ndarray
            One design's per-group candidate indices, (n_groups,) or (1, n_groups).
        """
        from ..analysis.support import banded_floor_cases, floor_band_warning

        design = self.space.problem.design
        if self.layout.point_hat is None or design.objective_band is not None:
            return []
        choice, k, factor = self._state(np.atleast_2d(group_choice)[:1], None)
        b = per_mount(self.candidates.b, choice)
        eta = per_mount(self.candidates.eta, choice)
        out = []
        for case in banded_floor_cases(self.study):
            freq = self.floor_grid(case)
            omega = 2 * np.pi * freq
            z = self.kernel.mount_coefficients(choice, k, b, eta, factor, omega)
            absolute = self.kernel.floor_motion(case, z, omega)[0] * case.displacement(freq)
            line = floor_band_warning(case, freq, absolute, as_written=False)
            if line is not None:
                out.append(line)
        return out

    # -- tolerance -------------------------------------------------------------------------------
    def robust_screen(
        self, group_choice: np.ndarray, tolerance: float, seed: int = 0
    ) -> tuple[Evaluation, RobustCheck]:
        """Screen for every stiffness within ±tolerance: the evaluation with robust flags and
        what was verified (see :func:`mountopt.batch.tolerance.robust_screen`)."""
        from .tolerance import robust_screen

        return robust_screen(self, group_choice, tolerance, seed)

    def feasible_share(
        self, group_choice: np.ndarray, tolerance: float, samples: int = 1000, seed: int = 0
    ) -> dict:
        """Yield of one design under stiffness scatter, uniform draws and the box's vertices
        (see :func:`mountopt.batch.tolerance.feasible_share`)."""
        from .tolerance import feasible_share

        return feasible_share(self, group_choice, tolerance, samples, seed)


def _accumulate(out, rows, case: RunningCase, total, motion, column: int) -> None:
    """Fold one running case's figures into the per-design maxima (T, displacement, force)."""
    ratio, floor = case_figures(case, total)
    if ratio is not None:
        out[0][rows] = np.fmax(out[0][rows], ratio)
    out[2][rows] = np.fmax(out[2][rows], _largest(floor))
    if motion is not None:
        moved = case_displacement(case, motion[:, :, column])
        out[1][rows] = np.fmax(out[1][rows], _largest(moved))
