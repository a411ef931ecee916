"""The floating-base quadruped as URDF (the same robot for Pinocchio, MuJoCo, Drake)."""

from __future__ import annotations

import sympy as sp

from derive.models.quadruped.parameters import NAME, PARAMS, P
from derive.models.quadruped.robot import JOINT_NAMES, robot_chain

URDF_AXES = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}
URDF_LIMIT = '<limit lower="-3.14159" upper="3.14159" effort="100" velocity="30"/>'


def urdf(**overrides: float) -> str:
    """The floating-base robot as URDF text: the platform is the root link, then the links of
    :func:`robot_chain` (the tree the generated functions are derived from), joints as Q_NAMES.

    Parameters are the defaults with ``overrides`` by name (unknown names raise ``KeyError``).
    Joint limits are not part of the model (±π, 100 N m, 30 rad/s are placeholders).
    """
    values = {prm.name: float(prm.default) for prm in PARAMS}
    for key, value in overrides.items():
        if key not in values:
            raise KeyError(f"unknown parameter {key!r}")
        values[key] = float(value)
    v = values
    subs = {P[name]: value for name, value in v.items()}

    def at(xyz) -> tuple[float, ...]:
        return tuple(float(sp.sympify(c).xreplace(subs)) for c in xyz)

    def num(x: float) -> str:
        return repr(float(x))

    def link(name: str, tag: str, com: tuple[float, float, float]) -> str:
        ixx, iyy, izz = (num(v[f"I_{tag}{a}"]) for a in "xyz")
        xyz = " ".join(num(c) for c in com)
        return (
            f'  <link name="{name}">\n    <inertial>\n      <origin xyz="{xyz}" rpy="0 0 0"/>\n'
            f'      <mass value="{num(v[f"m_{tag}"])}"/>\n'
            f'      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>\n'
            "    </inertial>\n  </link>\n"
        )

    def joint(name: str, parent: str, child: str, xyz, axis: str) -> str:
        origin = " ".join(num(c) for c in xyz)
        return (
            f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n'
            f'    <child link="{child}"/>\n    <origin xyz="{origin}" rpy="0 0 0"/>\n'
            f'    <axis xyz="{axis}"/>\n    {URDF_LIMIT}\n  </joint>\n'
        )

    out = ['<?xml version="1.0"?>\n', f'<robot name="{NAME}">\n']
    out.append(link("platform", "p", (0.0, 0.0, 0.0)))
    for name, parent, axis, k, offset, tag, com in robot_chain():
        out.append(link(name, tag, at(com)))
        out.append(joint(JOINT_NAMES[k], parent, name, at(offset), URDF_AXES[axis]))
    out.append("</robot>\n")
    return "".join(out)
