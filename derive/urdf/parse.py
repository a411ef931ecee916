"""Read a URDF file into a :class:`~derive.urdf.tree.RobotTree`, checking it on the way.

The XML is read by yourdfpy (0.0.60), not by hand and not by Pinocchio, so that the tests'
Pinocchio cross-check stays independent of the parser. yourdfpy rather than urdf-parser-py:
yourdfpy is maintained (a release in 2026, against urdf-parser-py's last PyPI release in 2021),
reads a file into plain dataclasses through lxml, and can skip the scene graph and every mesh
(``build_scene_graph=False, load_meshes=False``), so a URDF whose meshes are absent loads;
urdf-parser-py (ROS's reflection-based parser) offers the same elements but prints warnings for
unknown tags instead of ignoring them and is tied to ROS's release cycle.

yourdfpy is lenient where the URDF standard is not, so this module checks what it accepts
silently: it recovers malformed XML, gives a missing ``ixx`` the value 1 and a missing ``<mass>``
no value, lets two links share a name (the later one wins) and accepts any joint type. Those
become :class:`~derive.urdf.tree.UrdfError` here, with the file, the line and the element.
A ``<mimic>`` on a moving joint is kept as ``Body.mimic`` (q = multiplier q_master + offset, the
URDF meaning); on a fixed joint, which has no coordinate, it is ignored (as urdfdom does).

Conventions are Pinocchio's (Carpentier et al., "The Pinocchio C++ library", 2019), whose URDF
reader goes through urdfdom: the bodies are visited depth first from the root, the children of
a link **in the order of their joints' names** (urdfdom keeps the joints in a sorted map; on
a1 the legs come FL, FR, RL, RR although the file lists FR, FL, RR, RL); a fixed joint's child
link is merged into its parent body (mass, mass centre and inertia added exactly, eq. (1)
below) and stays a named frame; the root link is the base body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yourdfpy
from lxml import etree

from derive.urdf.tree import Body, Frame, Inertial, Mat3, Placement, RobotTree, UrdfError, Vec3

__all__ = ["UrdfError", "check_frames", "load"]

MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
"""URDF joint types that become a body, and the body kind each gives."""

KNOWN = {*MOVING, "fixed", "floating", "planar"}
"""Every joint type of the URDF standard."""

INERTIA_ATTRIBUTES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
LIMIT_ATTRIBUTES = {
    "limit": ("effort", "velocity", "lower", "upper"),
    "mimic": ("multiplier", "offset"),
}
"""Numeric attributes of a joint's elements, checked where present."""
EPS = float(np.finfo(float).eps)
IDENTITY = np.eye(4)


@dataclass
class _Sum:
    """Running mass properties of a body (Pinocchio's ``Inertia``: mass, lever, rotational)."""

    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


class _Context:
    """The file name and the source line of each element, for messages."""

    def __init__(self, source: str, root: etree._Element) -> None:
        self.source = source
        self.lines: dict[tuple[str, str], int] = {}
        for element in root:
            if element.tag in ("link", "joint") and element.get("name") is not None:
                self.lines.setdefault((element.tag, element.get("name")), element.sourceline)

    def error(self, kind: str, name: str | None, message: str) -> UrdfError:
        """An error naming the file, the line and the element (``kind`` 'link' or 'joint')."""
        line = self.lines.get((kind, name)) if name is not None else None
        where = f"{self.source}:{line}" if line else self.source
        what = f"{kind} '{name}'" if name is not None else kind
        return UrdfError(f"{where}: {what}: {message}")


def load(path: str | Path, base: str = "floating") -> RobotTree:
    """Read and check the URDF file ``path``.

    Parameters
    ----------
    path
        The URDF file. Meshes it refers to are neither needed nor read.
    base
        ``"floating"`` (the root body gets Pinocchio's free-flyer) or ``"fixed"`` (the root body
        is the universe). A URDF ``floating`` joint at the root means a floating base.

    Returns
    -------
    RobotTree
        The bodies after merging fixed joints, in Pinocchio's order, and every link as a frame.

    Raises
    ------
    UrdfError
        For a file that is missing, malformed or not a valid tree of rigid bodies; the message
        names the file and the element.
    """
    path = Path(path)
    source = path.name
    if base not in ("floating", "fixed"):
        raise UrdfError(f"{source}: base must be 'floating' or 'fixed', not {base!r}")
    if not path.is_file():
        raise UrdfError(f"{source}: no such file: {path}")
    try:
        root = etree.parse(str(path), etree.XMLParser(remove_comments=True)).getroot()
    except etree.XMLSyntaxError as error:
        raise UrdfError(f"{source}:{error.lineno}: malformed XML: {error.msg}") from error
    context = _Context(source, root)
    _check_elements(context, root)
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except (ValueError, KeyError, AttributeError, TypeError) as error:
        raise UrdfError(f"{source}: cannot be read: {error}") from error
    return _build(context, urdf.robot, base)


def check_frames(tree: RobotTree, names: list[str] | tuple[str, ...]) -> tuple[str, ...]:
    """Check that every name in ``names`` is a link of ``tree`` (the ``--frames`` option).

    Returns the names as a tuple; raises :class:`UrdfError` naming the file and the link.
    """
    links = {frame.name for frame in tree.frames}
    for name in names:
        if name not in links:
            raise UrdfError(
                f"{tree.source}: frame '{name}': not a link of robot '{tree.name}' "
                f"(links: {', '.join(sorted(links))})"
            )
    return tuple(names)


def _check_elements(context: _Context, root: etree._Element) -> None:
    """Check what yourdfpy would fill with defaults or fail on with a bare exception."""
    if root.tag != "robot":
        raise UrdfError(f"{context.source}: the root element is <{root.tag}>, not <robot>")
    if not root.get("name"):
        raise UrdfError(f"{context.source}: <robot> has no 'name' attribute")
    for element in root.iterchildren("link", "joint"):
        kind, name = element.tag, element.get("name")
        if not name:
            raise UrdfError(
                f"{context.source}:{element.sourceline}: a <{kind}> has no 'name' attribute"
            )
        if kind == "joint":
            if not element.get("type"):
                raise context.error(kind, name, "has no 'type' attribute")
            for tag in ("parent", "child"):
                if element.find(tag) is None or not element.find(tag).get("link"):
                    raise context.error(kind, name, f"needs <{tag} link='...'/>")
        for tag in ("origin", "axis"):
            for child in element.iter(tag):
                for attribute in ("xyz", "rpy"):
                    _numbers(context, kind, name, child, attribute)
        for tag, attributes in LIMIT_ATTRIBUTES.items():
            for child in element.iterchildren(tag) if kind == "joint" else ():
                for attribute in attributes:
                    if child.get(attribute) is not None:
                        _number(context, kind, name, child, attribute)
        inertial = element.find("inertial") if kind == "link" else None
        if inertial is not None:
            mass = inertial.find("mass")
            if mass is None or mass.get("value") is None:
                raise context.error(kind, name, "<inertial> needs <mass value='...'/>")
            inertia = inertial.find("inertia")
            missing = [a for a in INERTIA_ATTRIBUTES if inertia is None or inertia.get(a) is None]
            if missing:
                raise context.error(
                    kind, name, f"<inertial> needs <inertia> with {', '.join(missing)}"
                )
            for node, attributes in ((mass, ("value",)), (inertia, INERTIA_ATTRIBUTES)):
                for attribute in attributes:
                    _number(context, kind, name, node, attribute)


def _numbers(
    context: _Context, kind: str, name: str, element: etree._Element, attribute: str
) -> None:
    """Check that an ``xyz`` or ``rpy`` attribute, where present, is three finite numbers."""
    text = element.get(attribute)
    if text is None:
        return
    try:
        values = [float(word) for word in text.split()]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise context.error(
            kind, name, f"<{element.tag} {attribute}='{text}'> must be three finite numbers"
        )


def _number(
    context: _Context, kind: str, name: str, element: etree._Element, attribute: str
) -> None:
    """Check that an attribute is one finite number."""
    text = element.get(attribute)
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value):
        raise context.error(
            kind, name, f"<{element.tag} {attribute}='{text}'> must be a finite number"
        )


def _build(context: _Context, robot: yourdfpy.Robot, base: str) -> RobotTree:
    """The tree of bodies from yourdfpy's robot, after the structural checks."""
    links = _unique(context, "link", robot.links)
    joints = _unique(context, "joint", robot.joints)
    children: dict[str, list[yourdfpy.Joint]] = {name: [] for name in links}
    parent_joint: dict[str, yourdfpy.Joint] = {}
    for joint in joints.values():
        _check_joint(context, joint, links, joints)
        if joint.child in parent_joint:
            raise context.error(
                "link",
                joint.child,
                f"has two parents: joints '{parent_joint[joint.child].name}' and '{joint.name}'",
            )
        parent_joint[joint.child] = joint
        children[joint.parent].append(joint)
    for joint_list in children.values():
        joint_list.sort(key=lambda j: j.name)  # urdfdom's (hence Pinocchio's) child order
    for link in links.values():
        _check_inertial(context, link)

    roots = [name for name in links if name not in parent_joint]
    if not roots:
        raise UrdfError(f"{context.source}: no root link: the joints form a cycle")
    if len(roots) > 1:
        raise UrdfError(
            f"{context.source}: more than one root link: {', '.join(repr(r) for r in roots)} "
            "(every link but one must be the child of a joint)"
        )
    root = roots[0]
    root, base = _floating_root(context, root, children, links, base)

    builder = _Builder(context, links, children)
    builder.visit(root, body=builder.add_root(root), placement=IDENTITY)
    reached = {frame.name for frame in builder.frames}
    unreached = [name for name in links if name not in reached and name != roots[0]]
    if unreached:
        raise context.error(
            "link", unreached[0], "is not reachable from the root: the joints form a cycle"
        )
    order = {name: index for index, name in enumerate(links)}
    frames = tuple(sorted(builder.frames, key=lambda f: order[f.name]))
    leaves = tuple(f.name for f in frames if not children[f.name])
    bodies = tuple(builder.finish())
    for index, body in enumerate(bodies):
        _check_body(context, body, [f.name for f in builder.frames if f.body == index])
    return RobotTree(
        name=robot.name,
        source=context.source,
        base=base,
        bodies=bodies,
        frames=frames,
        leaves=leaves,
    )


def _unique(context: _Context, kind: str, items: list) -> dict:
    """Items by name, in file order; a name used twice is an error."""
    named: dict = {}
    for item in items:
        if item.name in named:
            raise context.error(kind, item.name, "name used twice")
        named[item.name] = item
    return named


def _check_joint(context: _Context, joint: yourdfpy.Joint, links: dict, joints: dict) -> None:
    """Type, links, axis and mimic of one joint."""
    if joint.type not in KNOWN:
        raise context.error(
            "joint",
            joint.name,
            f"unknown type '{joint.type}' (expected one of {', '.join(sorted(KNOWN))})",
        )
    if joint.type == "planar":
        raise context.error("joint", joint.name, "planar joints are not supported")
    for role, link in (("parent", joint.parent), ("child", joint.child)):
        if link not in links:
            raise context.error("joint", joint.name, f"{role} link '{link}' is not a link")
    if joint.parent == joint.child:
        raise context.error("joint", joint.name, "parent and child are the same link (a cycle)")
    if joint.type in ("revolute", "prismatic"):
        limit = joint.limit
        if limit is None or limit.effort is None or limit.velocity is None:
            raise context.error(
                "joint",
                joint.name,
                f"a {joint.type} joint needs <limit effort='...' velocity='...'/> "
                "(the URDF standard; lower and upper optional)",
            )
    if joint.type in MOVING and not np.linalg.norm(joint.axis) > 0.0:
        raise context.error("joint", joint.name, "axis must be non-zero")
    if joint.mimic is not None and joint.type in MOVING:
        master = joints.get(joint.mimic.joint)
        if master is None:
            raise context.error(
                "joint", joint.name, f"mimics '{joint.mimic.joint}', which is not a joint"
            )
        if master.type not in MOVING:
            raise context.error(
                "joint",
                joint.name,
                f"mimics '{joint.mimic.joint}', which is not a revolute, continuous or "
                "prismatic joint",
            )
        if master.mimic is not None:
            raise context.error(
                "joint", joint.name, f"mimics '{master.name}', which itself mimics a joint"
            )


def _check_inertial(context: _Context, link: yourdfpy.Link) -> None:
    """A link's mass non-negative and its inertia positive semi-definite (to round-off)."""
    if link.inertial is None:
        return
    mass = float(link.inertial.mass)
    if mass < 0.0:
        raise context.error("link", link.name, f"negative mass {mass}")
    moments = np.linalg.eigvalsh(np.asarray(link.inertial.inertia, dtype=float))
    if moments[0] < -_tolerance(moments):
        raise context.error(
            "link",
            link.name,
            f"inertia is not positive semi-definite (principal moments {_fmt(moments)})",
        )


def _check_body(context: _Context, body: Body, links: list[str]) -> None:
    """A body's merged inertia: positive definite if it has mass, and the triangle inequality.

    The principal moments of a body with a non-negative mass density satisfy
    I1 + I2 >= I3 for every ordering (Traversaro et al., "Identification of fully physical
    consistent inertial parameters using optimization on manifolds", 2016). They are checked
    on the merged body, the inertia the dynamics uses: a massless or rank-deficient placeholder
    link (a common dummy root link) is fine once merged with a real one.
    """
    inertial = body.inertial
    moments = np.linalg.eigvalsh(np.array(inertial.inertia))
    what = f"merged with {', '.join(links[1:])}, the body's " if len(links) > 1 else ""
    if inertial.mass > 0.0 and not moments[0] > 0.0:
        raise context.error(
            "link",
            body.name,
            f"{what}inertia is not positive definite although the mass is {inertial.mass} "
            f"(principal moments {_fmt(moments)})",
        )
    if moments[0] + moments[1] < moments[2] - _tolerance(moments):
        raise context.error(
            "link",
            body.name,
            f"{what}inertia breaks the triangle inequality: principal moments "
            f"{_fmt(moments)}, the two smaller must add up to at least the largest",
        )


def _tolerance(moments: np.ndarray) -> float:
    """Round-off allowed in the inertia checks: 1e-9 of the largest moment, >= 1e-15 kg m^2."""
    return max(1e-9 * float(np.max(np.abs(moments))), 1e-15)


def _fmt(values: np.ndarray) -> str:
    return ", ".join(f"{v:.6g}" for v in values)


def _floating_root(
    context: _Context, root: str, children: dict, links: dict, base: str
) -> tuple[str, str]:
    """A root link whose only joint is ``floating``: its child is the floating base body.

    The root link is then the world (it must be massless and is not a frame of the robot).
    """
    for joint in (j for js in children.values() for j in js):
        if joint.type == "floating" and joint.parent != root:
            raise context.error(
                "joint", joint.name, "a floating joint is allowed only at the root link"
            )
    floating = [j for j in children[root] if j.type == "floating"]
    if not floating:
        return root, base
    joint = floating[0]
    if len(children[root]) > 1:
        raise context.error(
            "joint", joint.name, f"a floating joint must be the root link '{root}''s only joint"
        )
    if base == "fixed":
        raise context.error("joint", joint.name, "a floating joint with base='fixed'")
    if joint.origin is not None and not np.allclose(joint.origin, IDENTITY, rtol=0, atol=0):
        raise context.error("joint", joint.name, "a floating joint's <origin> must be the identity")
    inertial = links[root].inertial
    if inertial is not None and float(inertial.mass) != 0.0:
        raise context.error("link", root, "the world link above a floating joint must be massless")
    return joint.child, "floating"


class _Builder:
    """Depth-first walk merging fixed joints (Pinocchio's ``parseTree``)."""

    def __init__(self, context: _Context, links: dict, children: dict) -> None:
        self.context = context
        self.links = links
        self.children = children
        self.bodies: list[dict] = []
        self.sums: list[_Sum] = []
        self.frames: list[Frame] = []

    def add_root(self, name: str) -> int:
        self.bodies.append(
            dict(
                name=name,
                parent=None,
                joint=None,
                kind="root",
                axis=(0.0, 0.0, 0.0),
                placement=_placement(IDENTITY),
                effort=None,
                velocity=None,
                lower=None,
                upper=None,
            )
        )
        self.sums.append(_Sum())
        return 0

    def visit(self, link: str, body: int, placement: np.ndarray) -> None:
        """Attach ``link`` (at ``placement`` in ``body``'s frame) and walk its children."""
        self.frames.append(Frame(name=link, body=body, placement=_placement(placement)))
        _append(self.sums[body], self.links[link].inertial, placement)
        for joint in self.children[link]:
            origin = IDENTITY if joint.origin is None else np.asarray(joint.origin, float)
            to_joint = placement @ origin
            if joint.type == "fixed":
                self.visit(joint.child, body, to_joint)
                continue
            axis = np.asarray(joint.axis, dtype=float)
            axis = axis / np.linalg.norm(axis)
            limit = joint.limit
            bounded = joint.type != "continuous" and limit is not None
            mimic = joint.mimic
            self.bodies.append(
                dict(
                    name=joint.child,
                    parent=body,
                    joint=joint.name,
                    kind=MOVING[joint.type],
                    axis=_vec(axis),
                    placement=_placement(to_joint),
                    effort=_opt(limit.effort) if limit is not None else None,
                    velocity=_opt(limit.velocity) if limit is not None else None,
                    lower=_opt(limit.lower) if bounded else None,
                    upper=_opt(limit.upper) if bounded else None,
                    mimic=(
                        None
                        if mimic is None
                        else (mimic.joint, float(mimic.multiplier), float(mimic.offset))
                    ),
                )
            )
            self.sums.append(_Sum())
            self.visit(joint.child, len(self.bodies) - 1, IDENTITY)

    def finish(self) -> list[Body]:
        return [
            Body(
                **fields,
                inertial=Inertial(mass=float(s.mass), com=_vec(s.com), inertia=_mat(s.inertia)),
            )
            for fields, s in zip(self.bodies, self.sums, strict=True)
        ]


def _append(total: _Sum, inertial: yourdfpy.Inertial | None, placement: np.ndarray) -> None:
    """Add a link's inertia, placed at ``placement`` in the body frame, to ``total``.

    With the link's mass centre c = R c_l + p and rotational inertia I = R I_l R^T in body axes
    (the URDF ``<inertial><origin>`` composed with ``placement``), the sum of two bodies is
    (Featherstone, "Rigid Body Dynamics Algorithms", 2008, sec. 2.12, as Pinocchio's
    ``Inertia::operator+=``)::

        m = m_a + m_b,  c = (m_a c_a + m_b c_b) / m,
        I = I_a + I_b + (m_a m_b / m) (|d|^2 1 - d d^T),  d = c_a - c_b.        (1)

    A massless sum keeps c = 0 (Pinocchio divides by max(m, eps)).
    """
    if inertial is None:
        return
    origin = IDENTITY if inertial.origin is None else np.asarray(inertial.origin, float)
    frame = placement @ origin
    rotation, translation = frame[:3, :3], frame[:3, 3]
    mass = float(inertial.mass)
    com = translation
    inertia = rotation @ np.asarray(inertial.inertia, float) @ rotation.T
    total_mass = total.mass + mass
    inverse = 1.0 / max(total_mass, EPS)
    d = total.com - com
    total.inertia = (
        total.inertia
        + inertia
        + (total.mass * mass * inverse) * (float(d @ d) * np.eye(3) - np.outer(d, d))
    )
    total.com = total.com * (total.mass * inverse) + (mass * inverse) * com
    total.mass = total_mass


def _placement(matrix: np.ndarray) -> Placement:
    return Placement(rotation=_mat(matrix[:3, :3]), translation=_vec(matrix[:3, 3]))


def _vec(values: np.ndarray) -> Vec3:
    return (float(values[0]), float(values[1]), float(values[2]))


def _mat(values: np.ndarray) -> Mat3:
    values_ = values + 0.0  # -0.0 -> 0.0 for readable, stable output
    return (_vec(values_[0]), _vec(values_[1]), _vec(values_[2]))


def _opt(value: float | None) -> float | None:
    return None if value is None else float(value)
