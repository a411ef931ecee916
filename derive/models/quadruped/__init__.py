"""Four-legged robot of Bennani & Giri (1996) by the natural orthogonal complement.

Frames. The single-leg mechanisms (``advance_*``) use the paper's leg frame: origin at the hip
O₁, fixed to the platform, x forward, z from the hip towards the hoof (down), y = z × x (right),
so gravity is ``+g e_z``; all twists are in these (inertial) axes. The angles follow from eq 29:
θ₂ about x (hip abduction), θ₃ about y' = R_x(θ₂) e_y (hip flexion), θ₄ about y' (knee); at
θ = 0 the leg hangs straight along +z. The whole floating-base robot (``mass_matrix`` ...) uses
the URDF convention: world z up, gravity ``-g e_z``, platform frame x forward, y left, z up, ZYX
Euler angles; its generalised velocities are the platform twist in platform axes
``ν = [u, v, w, p, q, r]`` (as in the hexapod report) and then the 16 joint rates.

Paper: M. Bennani, F. Giri, "Dynamic Modelling of a Four-legged Robot" (1996). Everything is
derived by :mod:`derive.mechanics.complement` and :mod:`derive.mechanics.spatial` from the
bodies and joints; the paper's printed T (eq 30-31), R_i (eq 3) and wrenches (eq 37) are typed
into :mod:`.printed` only to be compared in the equations document and the tests.

The package, one file a part:

- :mod:`.parameters`: the parameter vector (masses, inertias, lengths; all assumed);
- :mod:`.sequences`: the movement sequences as mechanisms (advance, hoof, balance, propelling);
- :mod:`.robot`: the whole floating-base robot, its recursions and its lane split;
- :mod:`.printed`: the paper's printed forms;
- :mod:`.document`: the equations document (derived beside printed, findings);
- :mod:`.functions`: the generated functions and :func:`build`;
- :mod:`.urdf_export`: the robot as URDF (:func:`urdf`).

Symbols in generated code (the paper's in brackets): ``th_2, th_3, th_4`` [θ₂, θ₃, θ₄],
``thd_*`` [θ̇], ``thdd_*`` [θ̈], ``C_2, C_3, C_4`` [C_i^m, the joint motor torques].
"""

from __future__ import annotations

from derive.models.quadruped.functions import build
from derive.models.quadruped.parameters import (
    CITE,
    HEXAPOD_CITE,
    NAME,
    P_SYMBOLS,
    PARAMS,
    REFERENCE,
    P,
)
from derive.models.quadruped.printed import printed_forms, printed_R_coriolis
from derive.models.quadruped.robot import LEGS, Q_ALL, Q_NAMES, V_NAMES, robot_inertia
from derive.models.quadruped.sequences import TH, THD, THDD, TORQUE
from derive.models.quadruped.urdf_export import urdf

__all__ = [
    "CITE",
    "HEXAPOD_CITE",
    "LEGS",
    "NAME",
    "PARAMS",
    "P_SYMBOLS",
    "Q_ALL",
    "Q_NAMES",
    "REFERENCE",
    "TH",
    "THD",
    "THDD",
    "TORQUE",
    "V_NAMES",
    "P",
    "build",
    "printed_R_coriolis",
    "printed_forms",
    "robot_inertia",
    "urdf",
]
