"""The isolation rule Ω/ω > √2 and single-degree-of-freedom transmissibility."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "ForcingRange",
    "IsolationVerdict",
    "isolation_over_ranges",
    "isolation_verdict",
    "mount_damping_ratio",
    "transmissibility_sdof",
]


def transmissibility_sdof(ratio: np.ndarray, damping_ratio: float) -> np.ndarray:
    """Single-DOF force (or motion) transmissibility.

    T(r) = √(1 + (2ζr)²) / √((1 − r²)² + (2ζr)²), r = Ω/ω; T < 1 exactly when r > √2.

    Parameters
    ----------
    ratio : numpy.ndarray
        Frequency ratio r = Ω/ω [-].
    damping_ratio : float
        ζ [-].
    """
    r = np.asarray(ratio, dtype=float)
    two_zeta_r = 2.0 * damping_ratio * r
    return np.sqrt(1.0 + two_zeta_r**2) / np.sqrt((1.0 - r**2) ** 2 + two_zeta_r**2)


def mount_damping_ratio(
    damping: float, stiffness: float, mass_share: float, loss_factor: float = 0.0
) -> float:
    """Damping ratio of one mount, ζ = b / (2√(c m)) (eq. 34).

    A loss factor η enters as its equivalent viscous damping at the mount's own frequency
    ω = √(c/m): b_eq = η c / ω (the same dissipation per cycle), so b + b_eq replaces b and
    ζ = b / (2√(c m)) + η / 2.

    Parameters
    ----------
    damping : float
        Viscous damping b along the load axis [N s/m].
    stiffness : float
        Stiffness c along the load axis [N/m].
    mass_share : float
        Mass m carried by the mount (static load / g) [kg].
    loss_factor : float
        Hysteretic loss factor η along the load axis [-].

    Returns
    -------
    float
        ζ [-]; nan when the mount carries no mass.
    """
    if mass_share <= 0.0 or stiffness <= 0.0:
        return float("nan")
    omega = np.sqrt(stiffness / mass_share)
    equivalent = damping + loss_factor * stiffness / omega
    return equivalent / (2.0 * np.sqrt(stiffness * mass_share))


@dataclass(frozen=True)
class IsolationVerdict:
    """Whether the running speeds lie in the isolation region of every suspension mode.

    Attributes
    ----------
    ratio : float or None
        speed_range[0] / highest natural frequency below speed_range[0] [-]; None if none.
    required : float
        Required ratio Ω_min/ω [-].
    ok : bool
        True when no natural frequency lies in
        [speed_range[0] / required, speed_range[1] · required].
    window_hz : tuple of float
        That forbidden window [Hz].
    offending : tuple of int
        Indices of the modes inside the window.
    """

    ratio: float | None
    required: float
    ok: bool
    window_hz: tuple[float, float]
    offending: tuple[int, ...]


def isolation_verdict(
    frequency_hz: np.ndarray, speed_range_hz: tuple[float, float], required: float = np.sqrt(2.0)
) -> IsolationVerdict:
    """Apply the isolation rule of DESIGN §5 to a set of natural frequencies.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        Natural frequencies [Hz].
    speed_range_hz : tuple of float
        Running frequencies (lowest, highest) [Hz].
    required : float
        Required ratio [-], √2 by default (T < 1 above it).
    """
    freqs = np.asarray(frequency_hz, dtype=float)
    low, high = speed_range_hz
    below = freqs[(freqs > 0.0) & (freqs < low)]
    ratio = float(low / below.max()) if below.size else None
    window = (low / required, high * required)
    offending = tuple(int(i) for i in np.flatnonzero((freqs >= window[0]) & (freqs <= window[1])))
    return IsolationVerdict(ratio, float(required), not offending, window, offending)


@dataclass(frozen=True)
class ForcingRange:
    """The forcing frequencies of one order in one operating range.

    Attributes
    ----------
    operation : str
        Name of the operating range.
    order : float
        Harmonic of the running speed [-].
    speed_range_hz : tuple of float
        Running speeds (lowest, highest) [Hz].
    """

    operation: str
    order: float
    speed_range_hz: tuple[float, float]

    @property
    def frequency_range_hz(self) -> tuple[float, float]:
        """Forcing frequencies order × speed (lowest, highest) [Hz]."""
        lo, hi = self.speed_range_hz
        return (self.order * lo, self.order * hi)


def isolation_over_ranges(
    frequency_hz: np.ndarray, ranges: tuple[ForcingRange, ...], required: float = np.sqrt(2.0)
) -> tuple[IsolationVerdict, ...]:
    """The isolation rule for every forcing range: no natural frequency in any window.

    The window of a range with forcing frequencies [f_lo, f_hi] is [f_lo/required,
    f_hi·required] (:func:`isolation_verdict`); the design is isolated when every verdict is.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        Natural frequencies [Hz].
    ranges : tuple of ForcingRange
        Every operation's orders.
    required : float
        Required ratio [-].

    Returns
    -------
    tuple of IsolationVerdict
        One per range, in the order given.
    """
    return tuple(isolation_verdict(frequency_hz, r.frequency_range_hz, required) for r in ranges)
