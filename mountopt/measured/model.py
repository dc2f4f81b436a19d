"""The model side of a comparison: mount-point responses of a study, scaled mounts, peaks."""

from __future__ import annotations

import numpy as np

from ..analysis import Excitation, Study, mount_forces
from ..analysis.scaling import scaled_study
from ..analysis.statics import static_summary
from ..dynamics import assemble
from .data import AXES
from .peaks import Peak, pick_peak

__all__ = ["ModelFRF", "scaled_study", "select_excitation"]

# Peak refinement: 4 zooms of 17 points shrink the bracket of two grid steps by 8⁴ = 4096;
# the final parabola is then exact to far below the measurement's resolution.
_ZOOMS = 4
_ZOOM_POINTS = 17


def _described(h) -> str:
    """``'crank' (unbalance, order 3, amplitude over speed)``: what kind an excitation is."""
    parts = [h.kind]
    if h.table is not None:
        parts.append("amplitude over speed")
    if h.order != 1.0:
        parts.append(f"order {h.order:g}")
    return f"{h.name!r} ({', '.join(parts)})"


def select_excitation(study: Study, name: str | None = None) -> Excitation:
    """The excitation a measurement was made with: the one named, or the first force.

    Measured FRFs are responses to a force of constant amplitude at one point (a shaker or
    an impact hammer), read at every frequency: the comparison and the calibration read a
    ``kind = "force"`` excitation with a constant ``amplitude`` at order 1. A rotating
    unbalance, a torque, an amplitude table or another order acts at a frequency set by the
    running speed, not at the measured frequency; they are named and refused.

    Raises
    ------
    ValueError
        When the problem has no such force, or the one named is of another kind.
    """
    forces = {e.name: e for e in study.excitations}
    others = [h for h in study.harmonics if h.name not in forces]
    need = (
        "a comparison with measured FRFs needs the force the measurement was made with: a "
        '[[excitations]] entry of kind "force" with a constant amplitude at order 1 (a '
        "shaker or impact hammer at that point)"
    )
    if name is not None:
        if name in forces:
            return forces[name]
        other = next((h for h in others if h.name == name), None)
        if other is not None:
            raise ValueError(
                f"excitation {_described(other)} is not a force of constant amplitude at "
                f"order 1; {need}"
            )
        known = ", ".join(repr(h.name) for h in study.harmonics) or "none"
        raise ValueError(f"no excitation {name!r} in the problem (it has {known})")
    if study.excitations:
        return study.excitations[0]
    if others:
        listed = ", ".join(_described(h) for h in others)
        raise ValueError(f"the problem's excitations are {listed}; {need}")
    raise ValueError(f"the problem has no [[excitations]]: {need}")


class ModelFRF:
    """Displacement responses at the mount points of a study, at any frequency.

    The model is linearised about its static operating point when a mount has a
    force–deflection curve; responses are by direct solve (exact at every frequency).

    Parameters
    ----------
    study : Study
        The study.
    excitation : str, optional
        Name of the excitation; the first by default.
    """

    def __init__(self, study: Study, excitation: str | None = None) -> None:
        self.study = study
        self.excitation = select_excitation(study, excitation)
        model = static_summary(study).model if study.curves else study.model
        self.model = model
        self.matrices = assemble(model)
        self.mount_names = tuple(m.name for m in study.mounts)
        self._grid: tuple[np.ndarray, np.ndarray] | None = None

    def mount_index(self, name: str) -> int:
        """Position of the mount called ``name`` among the mounts.

        Raises
        ------
        KeyError
            When there is no such mount.
        """
        try:
            return self.mount_names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def displacement(self, frequency_hz: np.ndarray) -> np.ndarray:
        """Complex displacement of every mount point, global axes.

        Parameters
        ----------
        frequency_hz : numpy.ndarray
            Frequencies [Hz].

        Returns
        -------
        numpy.ndarray
            Shape (nf, n_mounts, 3) [m], for the excitation's amplitude.
        """
        omega = 2 * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        return mount_forces(self.model, self.matrices, None, self.excitation, omega).displacement

    def channel(self, mount: str, axis: str, frequency_hz: np.ndarray) -> np.ndarray:
        """Complex displacement of one mount point along one global axis, shape (nf,) [m]."""
        return self._cached(frequency_hz)[:, self.mount_index(mount), AXES.index(axis)]

    def _cached(self, frequency_hz: np.ndarray) -> np.ndarray:
        """:meth:`displacement`, remembering the last grid of more than one frequency."""
        grid = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        if len(grid) == 1:
            return self.displacement(grid)
        if self._grid is None or not np.array_equal(self._grid[0], grid):
            self._grid = (grid, self.displacement(grid))
        return self._grid[1]

    def peak(
        self,
        mount: str,
        axis: str,
        band_hz: tuple[float, float] | None = None,
        grid_hz: np.ndarray | None = None,
    ) -> Peak:
        """Largest peak of the displacement amplitude of one channel, refined exactly.

        The largest interior local maximum on the grid is found as in
        :func:`~mountopt.measured.peaks.pick_peak`; the bracket between its two neighbouring
        grid points is then zoomed into (4 times, 17 points, the model solved at each) and
        the parabola through the best three points of the last zoom gives the peak (to
        ~1e-8 of the frequency for a 0.1 Hz grid).

        Parameters
        ----------
        mount, axis : str
            Channel.
        band_hz : tuple of float, optional
            Search band [Hz].
        grid_hz : numpy.ndarray, optional
            Search grid [Hz]; the study's response grid by default.
        """
        grid = self.study.frequency_hz if grid_hz is None else np.asarray(grid_hz, dtype=float)
        amplitude = np.abs(self.channel(mount, axis, grid))
        coarse = pick_peak(grid, amplitude, band_hz)
        if not coarse.interpolated:
            return coarse
        lo, hi = grid[coarse.index - 1], grid[coarse.index + 1]
        for _ in range(_ZOOMS):  # each zoom: one vectorised solve on a finer local grid
            local = np.linspace(lo, hi, _ZOOM_POINTS)
            values = np.abs(self.displacement(local)[:, self.mount_index(mount), AXES.index(axis)])
            best = int(np.clip(np.argmax(values), 1, _ZOOM_POINTS - 2))
            lo, hi = local[best - 1], local[best + 1]
        fine = pick_peak(local, values)
        return Peak(fine.frequency_hz, fine.amplitude, coarse.index, True)
