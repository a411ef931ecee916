"""Synthetic URDF text for what real robots rarely have, to test the URDF path against Pinocchio.

:func:`synthetic_urdf` writes a random but seeded (hence deterministic) kinematic tree with
prismatic joints, skew and unnormalised axes, inertial frames with rpy, massless links,
chains of fixed joints, omitted ``<origin>`` elements, and joints listed in an order that is
not their names' order (Pinocchio orders a link's children by joint name). :data:`PRESETS`
names the cases the tests use: a mixed branching tree, a 30-link chain, a fixed-base arm.

Every inertia is that of a solid box (principal moments m (b^2 + c^2) / 12 and so on), turned
by a random rotation, so each link is physically consistent and each merged body too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PRESETS", "Features", "preset", "synthetic_urdf"]


@dataclass(frozen=True)
class Features:
    """What a synthetic robot has.

    ``links`` moving joints (one link each, besides the root); ``branching`` a tree (each new
    link hangs from a random earlier one) or a chain; ``prismatic`` the share of prismatic
    joints; ``continuous`` the share of continuous ones; ``skew_axes`` random axes (written
    unnormalised) instead of the coordinate axes; ``inertial_rpy`` inertias given in a turned
    ``<inertial><origin rpy>`` frame (else as full matrices in link axes); ``massless`` some
    links without ``<inertial>`` (never a leaf body, so the mass matrix stays definite);
    ``fixed_chains`` fixed-joint links between bodies and as end frames; ``omit_origins`` some
    joints without ``<origin>``; ``world`` a massless root link ``world`` fixed to the base (the
    fixed-base arm's layout); ``mimic`` the last revolute joint mimics the first.
    """

    links: int = 8
    branching: bool = True
    prismatic: float = 0.25
    continuous: float = 0.15
    skew_axes: bool = True
    inertial_rpy: bool = True
    massless: bool = True
    fixed_chains: bool = True
    omit_origins: bool = True
    world: bool = False
    mimic: bool = False


PRESETS: dict[str, Features] = {
    "mixed": Features(),
    "chain30": Features(links=30, branching=False, prismatic=0.2, continuous=0.1),
    "fixed_base": Features(links=6, branching=False, prismatic=0.3, world=True),
    "branching": Features(links=12, branching=True, prismatic=0.0, skew_axes=False),
    "mimic": Features(links=5, branching=False, prismatic=0.0, continuous=0.0, mimic=True),
}
"""The named cases: pass one to :func:`preset`."""


def preset(name: str, seed: int = 0) -> str:
    """URDF text of the preset ``name`` (a key of :data:`PRESETS`)."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {', '.join(PRESETS)}, not {name!r}")
    return synthetic_urdf(PRESETS[name], seed=seed, name=f"synthetic_{name}")


def synthetic_urdf(features: Features = Features(), seed: int = 0, name: str = "synthetic") -> str:
    """URDF text of a random robot with ``features``, the same for the same ``seed``.

    Parameters
    ----------
    features
        What the robot has (:class:`Features`).
    seed
        Seed of the NumPy generator that draws the tree, the joints and the inertias.
    name
        The ``<robot name>``.

    Returns
    -------
    str
        The URDF document, one element per line.
    """
    if features.links < 1:
        raise ValueError(f"features.links must be at least 1, not {features.links}")
    writer = _Writer(np.random.default_rng(seed), features)
    return writer.document(name)


class _Writer:
    """Draws the robot and writes its elements."""

    def __init__(self, rng: np.random.Generator, features: Features) -> None:
        self.rng = rng
        self.features = features
        self.links: list[str] = []
        self.joints: list[str] = []

    def document(self, name: str) -> str:
        features, rng = self.features, self.rng
        root = "base"
        if features.world:
            self.links.append('  <link name="world"/>')
            self.joints.append(self.joint("world_to_base", "fixed", "world", root))
        self.links.append(self.link(root, mass=True))
        parents = [root]
        has_child: set[str] = set()
        moving: list[tuple[str, str]] = []
        for k in range(features.links):
            if features.branching and k > 0:
                parent = parents[int(rng.integers(0, len(parents)))]
            else:
                parent = parents[-1]
            if features.fixed_chains and rng.random() < 0.3:
                for _ in range(int(rng.integers(1, 3))):
                    link = f"spacer_{len(self.links)}"
                    self.links.append(self.link(link, mass=bool(rng.random() < 0.5)))
                    self.joints.append(self.joint(f"fix_{link}", "fixed", parent, link))
                    parent = link
            child = f"link_{k}"
            kind = self.kind()
            has_child.add(parent)
            joint = f"j{int(rng.integers(0, 1000)):03d}_{k}"
            master = None
            if features.mimic and k == features.links - 1 and moving:
                kind, master = "revolute", moving[0][0]
            self.joints.append(self.joint(joint, kind, parent, child, master=master))
            if kind != "fixed":
                moving.append((joint, kind))
            parents.append(child)
        for k in range(features.links):
            link = f"link_{k}"
            leaf = link not in has_child
            massless = features.massless and not leaf and rng.random() < 0.3
            self.links.append(self.link(link, mass=not massless))
            if leaf and features.fixed_chains:
                tip = f"tip_{k}"
                self.links.append(self.link(tip, mass=bool(rng.random() < 0.5)))
                self.joints.append(self.joint(f"fix_{tip}", "fixed", link, tip))
        order = rng.permutation(len(self.joints))
        body = self.links + [self.joints[i] for i in order]
        return f'<?xml version="1.0"?>\n<robot name="{name}">\n' + "\n".join(body) + "\n</robot>\n"

    def kind(self) -> str:
        draw = self.rng.random()
        if draw < self.features.prismatic:
            return "prismatic"
        if draw < self.features.prismatic + self.features.continuous:
            return "continuous"
        return "revolute"

    def joint(self, name: str, kind: str, parent: str, child: str, master: str | None = None):
        rng, features = self.rng, self.features
        lines = [f'  <joint name="{name}" type="{kind}">']
        lines.append(f'    <parent link="{parent}"/>')
        lines.append(f'    <child link="{child}"/>')
        if not (features.omit_origins and rng.random() < 0.25):
            xyz = rng.uniform(-0.2, 0.2, 3)
            rpy = rng.uniform(-math.pi, math.pi, 3)
            lines.append(f'    <origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>')
        if kind != "fixed":
            if features.skew_axes:
                axis = rng.uniform(-1.5, 1.5, 3)
            else:
                axis = np.zeros(3)
                axis[int(rng.integers(0, 3))] = float(rng.choice([-1.0, 1.0]))
            lines.append(f'    <axis xyz="{_fmt(axis)}"/>')
            span = 0.3 if kind == "prismatic" else 2.5
            if kind == "continuous":
                lines.append('    <limit effort="20" velocity="8"/>')
            else:
                lines.append(
                    f'    <limit lower="{-span:g}" upper="{span:g}" effort="20" velocity="8"/>'
                )
        if master is not None:
            lines.append(f'    <mimic joint="{master}" multiplier="-0.5" offset="0.1"/>')
        lines.append("  </joint>")
        return "\n".join(lines)

    def link(self, name: str, mass: bool) -> str:
        if not mass:
            return f'  <link name="{name}"/>'
        rng = self.rng
        m = float(rng.uniform(0.2, 3.0))
        a, b, c = rng.uniform(0.03, 0.3, 3)
        moments = m / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        rpy = rng.uniform(-math.pi, math.pi, 3)
        com = rng.uniform(-0.1, 0.1, 3)
        if self.features.inertial_rpy:
            inertia = np.diag(moments)
            origin = f'      <origin xyz="{_fmt(com)}" rpy="{_fmt(rpy)}"/>'
        else:
            rotation = _rpy(rpy)
            inertia = rotation @ np.diag(moments) @ rotation.T
            origin = f'      <origin xyz="{_fmt(com)}"/>'
        i = inertia
        return "\n".join(
            [
                f'  <link name="{name}">',
                "    <inertial>",
                origin,
                f'      <mass value="{m:.6g}"/>',
                f'      <inertia ixx="{i[0, 0]:.6g}" ixy="{i[0, 1]:.6g}" ixz="{i[0, 2]:.6g}" '
                f'iyy="{i[1, 1]:.6g}" iyz="{i[1, 2]:.6g}" izz="{i[2, 2]:.6g}"/>',
                "    </inertial>",
                "  </link>",
            ]
        )


def _rpy(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _fmt(values: np.ndarray) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)
