"""The kinematic tree read from a URDF: what the parser hands the engine.

Plain frozen dataclasses of Python floats, so that the symbolic engine
(``derive.urdf.model``) never sees an XML element and the parser
(``derive.urdf.parse``) never sees a sympy expression. The conventions are
Pinocchio's (Carpentier et al., "The Pinocchio C++ library", 2019): bodies in
depth-first order, fixed joints merged into the parent body, and every link
kept as a named frame. The children of a link come in the order of their
joints' names, not in file order: Pinocchio reads URDFs through urdfdom, which
keeps the joints in a sorted map (a1's legs: FL, FR, RL, RR, while the file
lists FR, FL, RR, RL); ``pin.buildModelFromUrdf`` shows it.
"""

from __future__ import annotations

from dataclasses import dataclass

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]  # row-major


@dataclass(frozen=True)
class Placement:
    """A rigid transform: ``x_parent = rotation @ x_child + translation``."""

    rotation: Mat3
    translation: Vec3


@dataclass(frozen=True)
class Inertial:
    """Mass properties of a body, in the body's frame.

    ``mass`` in kg, ``com`` (the mass centre) in m, ``inertia`` in kg m^2 about
    the mass centre in body axes (the URDF ``<inertial><origin rpy>`` applied).
    """

    mass: float
    com: Vec3
    inertia: Mat3


@dataclass(frozen=True)
class Body:
    """A moving body after merging fixed joints.

    ``name`` is its (first) link's name; ``parent`` its parent's index in
    ``RobotTree.bodies`` (None for the root); ``joint`` the URDF joint name
    (None for the root); ``kind`` "revolute" (continuous too), "prismatic" or
    "root"; ``axis`` a unit vector in the body's frame (the joint frame);
    ``placement`` the joint frame in the parent body's frame at q = 0 (fixed
    joints in between folded in); ``inertial`` the own link plus every
    fixed-attached link, combined exactly; the limits from ``<limit>`` (None
    when absent); ``mimic`` (master joint, multiplier, offset) for a joint
    whose q = multiplier * q_master + offset.
    """

    name: str
    parent: int | None
    joint: str | None
    kind: str
    axis: Vec3
    placement: Placement
    inertial: Inertial
    effort: float | None
    velocity: float | None
    lower: float | None
    upper: float | None
    mimic: tuple[str, float, float] | None = None


@dataclass(frozen=True)
class Frame:
    """A named frame (every link, merged ones too), rigidly attached to a body."""

    name: str
    body: int
    placement: Placement


@dataclass(frozen=True)
class RobotTree:
    """A robot as a tree of bodies.

    ``source`` is the URDF's file name (no directory) for messages and docs;
    ``base`` "floating" or "fixed"; ``bodies[0]`` is the root and the bodies
    are in Pinocchio's joint order (depth first, children by joint name);
    ``frames`` holds every link in URDF order; ``leaves`` the leaf links
    (feet, hands), the default frame names.
    """

    name: str
    source: str
    base: str
    bodies: tuple[Body, ...]
    frames: tuple[Frame, ...]
    leaves: tuple[str, ...]


class UrdfError(ValueError):
    """A URDF that cannot be read; the message names the file and the element."""
