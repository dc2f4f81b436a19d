"""The numerical kernel: pure numpy/scipy rigid-body dynamics of machines on mounts.

It knows nothing of files, the command line or CasADi: every quantity is an SI array.
"""

from .assembly import COORDINATES, Model, SystemMatrices, assemble
from .base_excitation import floor_load, floor_response, mount_phase_lags
from .elements import ElasticElement, point_jacobian, skew
from .isolation import (
    IsolationVerdict,
    isolation_verdict,
    mount_damping_ratio,
    transmissibility_sdof,
)
from .mass import InertiaError, RigidBody, box_body, check_inertia, combine_bodies
from .modes import (
    DampedModes,
    UndampedModes,
    damped_modes,
    kinetic_energy_shares,
    match_to_damped,
    modal_assurance,
    overdamped_partners,
    state_matrices,
    undamped_modes,
)
from .response import (
    element_deformation,
    element_force,
    receptance_direct,
    receptance_modal,
    response_direct,
    response_modal,
)
from .static import StaticState, UnderSupportedError, static_state
from .support import FreeMotions, free_motions_of, undamped_modes_with_free
from .tilt import largest_tilt, tilt_rows

__all__ = [
    "COORDINATES",
    "DampedModes",
    "ElasticElement",
    "FreeMotions",
    "InertiaError",
    "IsolationVerdict",
    "Model",
    "RigidBody",
    "StaticState",
    "SystemMatrices",
    "UndampedModes",
    "UnderSupportedError",
    "assemble",
    "box_body",
    "check_inertia",
    "combine_bodies",
    "damped_modes",
    "element_deformation",
    "element_force",
    "floor_load",
    "floor_response",
    "free_motions_of",
    "isolation_verdict",
    "kinetic_energy_shares",
    "largest_tilt",
    "match_to_damped",
    "modal_assurance",
    "mount_damping_ratio",
    "mount_phase_lags",
    "overdamped_partners",
    "point_jacobian",
    "receptance_direct",
    "receptance_modal",
    "response_direct",
    "response_modal",
    "skew",
    "state_matrices",
    "static_state",
    "tilt_rows",
    "transmissibility_sdof",
    "undamped_modes",
    "undamped_modes_with_free",
]
