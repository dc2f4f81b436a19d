"""Static state under gravity: C δ_st = F_g, then load and compression per mount."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assembly import Model, SystemMatrices
from .support import FreeMotions, free_motions_of

__all__ = ["StaticState", "UnderSupportedError", "require_carried", "static_state"]


class UnderSupportedError(ValueError):
    """The mounts do not hold the model: its stiffness matrix is singular under gravity."""


@dataclass(frozen=True)
class StaticState:
    """Static equilibrium of a linear model under its own weight.

    Attributes
    ----------
    coordinates : numpy.ndarray
        δ_st on the kept coordinates, shape (n,) [m, rad].
    deformation : numpy.ndarray
        Local translational deformation e_s of every element, shape (n_elements, 3) [m].
    force : numpy.ndarray
        Force each element passes to its second end, global axes, shape (n_elements, 3) [N].
    """

    coordinates: np.ndarray
    deformation: np.ndarray
    force: np.ndarray

    @property
    def compression(self) -> np.ndarray:
        """Compression along each element's local load axis y, positive when compressed [m]."""
        return -self.deformation[:, 1]

    def load(self, stiffness: np.ndarray) -> np.ndarray:
        """Force along each element's load axis, positive in compression [N].

        Parameters
        ----------
        stiffness : numpy.ndarray
            Load-axis stiffness of each element, shape (n_elements,) [N/m].
        """
        return stiffness * self.compression


def require_carried(free: FreeMotions, load: np.ndarray) -> None:
    """Refuse a load that does work on a free motion: no static equilibrium exists then.

    C is symmetric, so C δ = F has a solution exactly when F is orthogonal to the null space
    of C (the free motions, found from the structure by :func:`free_motions_of`).

    Parameters
    ----------
    free : FreeMotions
        The model's free motions.
    load : numpy.ndarray
        Generalised force, shape (n,) [N, N m].

    Raises
    ------
    UnderSupportedError
        Naming the free motions the load moves.
    """
    loaded = free.loaded_by(load)
    if len(loaded):
        named = "; ".join(free.descriptions[i] for i in loaded)
        raise UnderSupportedError(
            f"the mounts cannot carry the weight: nothing restrains {named} (a free motion); "
            "add mounts or stiffness in that direction"
        )


def _solve_on_restrained(free: FreeMotions, stiffness: np.ndarray, load: np.ndarray) -> np.ndarray:
    """C δ = F on the complement of the free motions (gravity checked not to load them).

    C is symmetric, so its range is orthogonal to its null space (the free motions F): with Q
    an orthonormal basis of the complement of F, δ = Q (Qᵀ C Q)⁻¹ Qᵀ F_g exactly when gravity
    does no work on a free motion (Fᵀ F_g = 0, :func:`require_carried`). Without free motions
    Q is the identity and this is the plain Cholesky solve.
    """
    complement = scipy.linalg.null_space(free.vectors.T) if free.count else np.eye(len(load))
    reduced = complement.T @ stiffness @ complement
    try:
        factor = scipy.linalg.cho_factor(reduced, lower=True)
    except np.linalg.LinAlgError:
        raise UnderSupportedError(
            "the mounts cannot carry the weight: the stiffness matrix is singular to double "
            "precision although every motion is restrained (stiffnesses too far apart)"
        ) from None
    return complement @ scipy.linalg.cho_solve(factor, complement.T @ load)


def static_state(model: Model, matrices: SystemMatrices) -> StaticState:
    """Solve C δ_st = F_g and the element deformations and forces that follow.

    Parameters
    ----------
    model : Model
        The model; gravity acts towards −vertical on every body.
    matrices : SystemMatrices
        Its assembled matrices.

    Returns
    -------
    StaticState
        The static equilibrium.

    Raises
    ------
    UnderSupportedError
        When gravity does work on a free motion (a motion the mounts and joints leave
        unrestrained, found from the structure before any solve), or when C is singular to
        double precision on the restrained motions.
    """
    load = model.gravity_load()
    free = free_motions_of(model)  # from the structure: a Cholesky factor of a numerically
    require_carried(free, load)  # singular C can succeed and return a false equilibrium
    coordinates = _solve_on_restrained(free, matrices.stiffness, load)
    deformation = model.element_jacobians[:, :3] @ coordinates
    stiffness = np.array([e.stiffness for e in model.elements]).reshape(-1, 3)
    axes = np.array([e.axes for e in model.elements]).reshape(-1, 3, 3)
    force = np.einsum("sa,sab->sb", stiffness * deformation, axes)
    return StaticState(coordinates, deformation, force)
