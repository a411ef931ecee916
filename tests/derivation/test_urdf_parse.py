"""The URDF reader (derive/urdf/parse.py) against Pinocchio's, and its refusals.

Pinocchio (``pin.buildModelFromUrdf``, urdfdom underneath) is the oracle for the body order,
the joint names, the joint placements and axes, the frames and the merged mass properties;
the checks run on real robots of example-robot-data and on the synthetic URDFs.
"""

from __future__ import annotations

import importlib.metadata
import math
from pathlib import Path

import numpy as np
import pytest

from derive.urdf.parse import UrdfError, check_frames, load
from derive.urdf.synthetic import PRESETS, Features, preset, synthetic_urdf
from derive.urdf.tree import RobotTree

pin = pytest.importorskip("pinocchio")

ROBOTS = Path(
    str(
        importlib.metadata.distribution("example-robot-data").locate_file(
            "cmeel.prefix/share/example-robot-data/robots"
        )
    )
)
REAL = {
    "solo12": "solo_description/robots/solo12.urdf",
    "a1": "a1_description/urdf/a1.urdf",
    "anymal_b": "anymal_b_simple_description/robots/anymal.urdf",
    "talos": "talos_data/robots/talos_reduced.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "romeo": "romeo_description/urdf/romeo.urdf",
    "panda": "panda_description/urdf/panda.urdf",
}
TOL = 1e-12  # merged inertias and placements against Pinocchio's (both from the same text)


def pinocchio_model(path: Path, base: str):
    if base == "floating":
        return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    return pin.buildModelFromUrdf(str(path))


def assert_matches_pinocchio(tree: RobotTree, path: Path) -> None:
    """Order, names, placements, axes, merged inertias and frames equal Pinocchio's."""
    model = pinocchio_model(path, tree.base)
    offset = 1 if tree.base == "floating" else 0  # Pinocchio's joint index of bodies[0]
    assert model.njoints == len(tree.bodies) + offset
    assert list(model.names)[1 + offset :] == [b.joint for b in tree.bodies[1:]]
    data = model.createData()
    q0 = pin.neutral(model)
    for i, body in enumerate(tree.bodies):
        joint = i + offset
        inertia = model.inertias[joint]
        assert abs(inertia.mass - body.inertial.mass) <= TOL * max(1.0, inertia.mass)
        np.testing.assert_allclose(body.inertial.com, inertia.lever, rtol=0, atol=TOL)
        np.testing.assert_allclose(body.inertial.inertia, inertia.inertia, rtol=0, atol=TOL)
        if body.parent is None:
            continue
        assert model.parents[joint] == body.parent + offset
        placement = model.jointPlacements[joint]
        np.testing.assert_allclose(body.placement.rotation, placement.rotation, atol=TOL)
        np.testing.assert_allclose(body.placement.translation, placement.translation, atol=TOL)
        # the joint's motion subspace: the body's local twist for a unit rate of its joint
        v = np.zeros(model.nv)
        v[model.joints[joint].idx_v] = 1.0
        pin.forwardKinematics(model, data, q0, v)
        twist = data.v[joint]
        moving, still = (
            (twist.angular, twist.linear)
            if body.kind == "revolute"
            else (twist.linear, twist.angular)
        )
        np.testing.assert_allclose(moving, body.axis, atol=TOL)
        np.testing.assert_allclose(still, 0.0, atol=TOL)
        assert math.isclose(np.linalg.norm(body.axis), 1.0, rel_tol=1e-15)
    for frame in tree.frames:
        theirs = model.frames[model.getFrameId(frame.name, pin.FrameType.BODY)]
        assert theirs.parentJoint == frame.body + offset, frame.name
        np.testing.assert_allclose(frame.placement.rotation, theirs.placement.rotation, atol=TOL)
        np.testing.assert_allclose(
            frame.placement.translation, theirs.placement.translation, atol=TOL
        )


@pytest.mark.parametrize("robot", sorted(REAL))
def test_real_robot_matches_pinocchio(robot):
    path = ROBOTS / REAL[robot]
    tree = load(path)
    assert tree.base == "floating" and tree.source == path.name
    assert_matches_pinocchio(tree, path)


def test_fixed_base_matches_pinocchio():
    path = ROBOTS / REAL["panda"]
    tree = load(path, base="fixed")
    assert tree.base == "fixed"
    assert_matches_pinocchio(tree, path)


def test_solo12_tree():
    tree = load(ROBOTS / REAL["solo12"])
    assert tree.name == "solo"
    assert tree.leaves == ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
    assert [b.joint for b in tree.bodies[1:4]] == ["FL_HAA", "FL_HFE", "FL_KFE"]
    assert all(b.kind == "revolute" for b in tree.bodies[1:])
    # the feet are fixed-joint links: frames of the shanks, not bodies
    feet = {f.name: f for f in tree.frames if f.name in tree.leaves}
    assert {tree.bodies[f.body].name for f in feet.values()} == {
        "FL_LOWER_LEG",
        "FR_LOWER_LEG",
        "HL_LOWER_LEG",
        "HR_LOWER_LEG",
    }
    # total mass: the sum of every <mass> in the file (2.5 kg robot, 1e-12 relative)
    total = sum(b.inertial.mass for b in tree.bodies)
    text = (ROBOTS / REAL["solo12"]).read_text()
    masses = [float(m.split('"')[1]) for m in text.split("<mass value=")[1:]]
    assert math.isclose(total, sum(masses), rel_tol=1e-12)


def test_a1_children_in_joint_name_order():
    """Pinocchio (urdfdom's sorted map) orders children by joint name: FL, FR, RL, RR."""
    tree = load(ROBOTS / REAL["a1"])
    hips = [b.joint for b in tree.bodies if b.joint and b.joint.endswith("hip_joint")]
    assert hips == ["FL_hip_joint", "FR_hip_joint", "RL_hip_joint", "RR_hip_joint"]
    text = (ROBOTS / REAL["a1"]).read_text()
    assert text.index('"FR_hip_joint"') < text.index('"FL_hip_joint"')  # file order differs


@pytest.mark.parametrize("base", ["floating", "fixed"])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_synthetic_matches_pinocchio(tmp_path, name, seed, base):
    path = tmp_path / f"{name}.urdf"
    path.write_text(preset(name, seed))
    tree = load(path, base)
    assert_matches_pinocchio(tree, path)


def test_synthetic_has_what_it_promises(tmp_path):
    """Each preset really exercises its feature (else the Pinocchio check would be empty)."""
    trees = {}
    for name in PRESETS:
        path = tmp_path / f"{name}.urdf"
        path.write_text(preset(name, 0))
        trees[name] = load(path)
    chain = trees["chain30"]
    assert len(chain.bodies) == 31
    assert all(b.parent == i for i, b in enumerate(chain.bodies[1:]))
    assert any(b.kind == "prismatic" for b in chain.bodies)
    skew = [b.axis for b in chain.bodies[1:] if sum(abs(a) > 1e-9 for a in b.axis) > 1]
    assert len(skew) == 30
    assert any(b.inertial.mass == 0.0 for b in trees["mixed"].bodies)
    assert len(trees["mixed"].frames) > len(trees["mixed"].bodies)  # fixed-joint links
    assert trees["fixed_base"].bodies[0].name == "world"
    assert len({b.parent for b in trees["branching"].bodies[1:]}) > 2
    mimic = trees["mimic"].bodies[-1].mimic
    assert mimic == (trees["mimic"].bodies[1].joint, -0.5, 0.1)


def test_synthetic_is_deterministic():
    assert synthetic_urdf(seed=3) == synthetic_urdf(seed=3)
    assert synthetic_urdf(seed=3) != synthetic_urdf(seed=4)
    with pytest.raises(ValueError, match=r"features\.links"):
        synthetic_urdf(Features(links=0))
    with pytest.raises(ValueError, match="preset"):
        preset("nope")


def inertial(mass: float = 1.0, diag: str = 'ixx="1" iyy="1" izz="1"', origin: str = "") -> str:
    return (
        f'<inertial>{origin}<mass value="{mass}"/>'
        f'<inertia {diag} ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def robot(*elements: str, name: str = "r") -> str:
    return f'<robot name="{name}">' + "".join(elements) + "</robot>"


def link(name: str, body: str | None = None) -> str:
    return f'<link name="{name}">{inertial() if body is None else body}</link>'


def joint(name: str, parent: str, child: str, kind: str = "revolute", extra: str = "") -> str:
    limit = '<limit effort="1" velocity="2"/>' if kind in ("revolute", "prismatic") else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
        f'<child link="{child}"/>{limit}{extra}</joint>'
    )


def write(tmp_path: Path, text: str, name: str = "bad.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_rpy_is_fixed_axis_roll_pitch_yaw(tmp_path):
    """URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll); an omitted <origin> is the identity."""
    r, p, y = 0.3, -0.7, 1.1
    text = robot(
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "a", "b", extra=f'<origin xyz="1 2 3" rpy="{r} {p} {y}"/>'),
        joint("j2", "b", "c", extra='<axis xyz="0 0 2"/>'),
    )
    tree = load(write(tmp_path, text, "rpy.urdf"))
    cx, sx, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    cz, sz = math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    np.testing.assert_allclose(tree.bodies[1].placement.rotation, rz @ ry @ rx, atol=1e-15)
    assert tree.bodies[1].placement.translation == (1.0, 2.0, 3.0)
    assert tree.bodies[1].axis == (1.0, 0.0, 0.0)  # the URDF default axis
    assert tree.bodies[2].placement.rotation == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    assert tree.bodies[2].placement.translation == (0.0, 0.0, 0.0)
    assert tree.bodies[2].axis == (0.0, 0.0, 1.0)  # normalised


def test_fixed_merge_is_exact(tmp_path):
    """Two unit masses 2 m apart: m = 2, c midway, I = I_a + R I_b R^T + (1/2)(|d|^2 1 - d d^T)."""
    child = inertial(
        1.0, 'ixx="0.1" iyy="0.2" izz="0.3"', '<origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>'
    )
    text = robot(
        link("a", inertial(1.0, 'ixx="0.1" iyy="0.2" izz="0.3"')),
        link("b", child),
        link("c", ""),
        joint("weld", "a", "b", "fixed", '<origin xyz="2 0 0"/>'),
        joint("j", "b", "c", extra='<origin xyz="0 1 0"/>'),
    )
    tree = load(write(tmp_path, text, "merge.urdf"))
    assert len(tree.bodies) == 2
    root = tree.bodies[0].inertial
    assert root.mass == 2.0
    np.testing.assert_allclose(root.com, (1.0, 0.0, 0.0), atol=1e-15)
    # b turned 90 degrees about z swaps its x and y moments; d = (2, 0, 0) adds 2 to y and z
    np.testing.assert_allclose(
        np.diag(root.inertia), (0.1 + 0.2, 0.2 + 0.1 + 2, 0.6 + 2), atol=1e-15
    )
    # the moving joint behind the weld is placed through it, and c has no <inertial>: massless
    assert tree.bodies[1].placement.translation == (2.0, 1.0, 0.0)
    assert tree.bodies[1].inertial.mass == 0.0
    assert [(f.name, f.body) for f in tree.frames] == [("a", 0), ("b", 0), ("c", 1)]
    assert tree.frames[1].placement.translation == (2.0, 0.0, 0.0)
    assert tree.leaves == ("c",)


def test_format_does_not_matter(tmp_path):
    """Elements across lines, comments, attribute order and unknown attributes change nothing."""
    compact = robot(
        link("base"),
        link("leg"),
        joint(
            "hip", "base", "leg", extra='<origin xyz="0.1 0 0" rpy="0 0.2 0"/><axis xyz="0 1 0"/>'
        ),
    )
    spread = """<?xml version="1.0"?>
<!-- a comment before the robot -->
<robot   vendor="ignored"
         name="r">
  <link name="base" colour="blue"><!-- a comment in a link -->
    <inertial>
      <inertia izz="1" iyz="0" iyy="1"
               ixz="0" ixy="0"
               ixx="1"/>
      <mass value="1"/>
    </inertial>
    <gazebo reference="base"><material>Gazebo/Grey</material></gazebo>
  </link>
  <joint type="revolute"
         name="hip">
    <axis xyz="  0 1
                 0 "/>
    <child link="leg"/>
    <origin rpy="0 0.2 0" xyz="0.1 0 0"/>
    <parent link="base"/>
    <dynamics damping="0.1"/>
    <limit velocity="2"
           effort="1"/>
  </joint>
  <transmission name="t"><joint name="hip"/></transmission>
  <link name="leg">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
</robot>
"""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    assert load(write(tmp_path / "a", compact, "r.urdf")) == load(
        write(tmp_path / "b", spread, "r.urdf")
    )


def test_floating_joint_at_the_root(tmp_path):
    body = robot(link("world", ""), link("base"), link("leg"), joint("hip", "base", "leg"))
    text = body.replace("</robot>", joint("free", "world", "base", "floating") + "</robot>")
    path = write(tmp_path, text, "float.urdf")
    tree = load(path)
    assert tree.base == "floating" and tree.bodies[0].name == "base"
    assert [f.name for f in tree.frames] == ["base", "leg"]  # the world is not a robot link
    model = pin.buildModelFromUrdf(str(path))  # Pinocchio: the floating joint is a free-flyer
    assert model.joints[1].shortname() == "JointModelFreeFlyer"
    assert list(model.names)[2:] == ["hip"]
    np.testing.assert_allclose(tree.bodies[0].inertial.inertia, model.inertias[1].inertia)
    with pytest.raises(UrdfError, match=r"float.urdf:\d+: joint 'free': .*base='fixed'"):
        load(path, base="fixed")


GOOD = (link("base"), link("leg"), joint("hip", "base", "leg"))


def bad(*replace: tuple[str, str], add: str = "") -> str:
    text = robot(*GOOD)
    for old, new in replace:
        assert old in text
        text = text.replace(old, new)
    return text.replace("</robot>", add + "</robot>")


BAD = {
    "malformed XML": (bad(("</joint>", "</joint")), r"bad.urdf:1: malformed XML"),
    "unknown joint type": (
        bad(('type="revolute"', 'type="ball"')),
        r"bad.urdf:1: joint 'hip': unknown type 'ball'",
    ),
    "planar joint": (
        bad(('type="revolute"', 'type="planar"')),
        r"joint 'hip': planar joints are not supported",
    ),
    "two roots": (bad(add=link("other")), r"bad.urdf: more than one root link: 'base', 'other'"),
    "cycle without a root": (
        bad(add=joint("back", "leg", "base")),
        r"bad.urdf: no root link: the joints form a cycle",
    ),
    "cycle beside the root": (
        bad(add=link("x") + link("y") + joint("xy", "x", "y") + joint("yx", "y", "x")),
        r"link 'x': is not reachable from the root: the joints form a cycle",
    ),
    "two parents": (
        bad(add=link("arm") + joint("shoulder", "arm", "leg") + joint("s0", "base", "arm")),
        r"link 'leg': has two parents: joints 'hip' and 'shoulder'",
    ),
    "duplicate link": (bad(add=link("leg")), r"bad.urdf:1: link 'leg': name used twice"),
    "duplicate joint": (
        bad(add=link("arm") + joint("hip", "base", "arm")),
        r"joint 'hip': name used twice",
    ),
    "negative mass": (
        bad(('<mass value="1.0"/>', '<mass value="-2"/>')),
        r"link 'base': negative mass -2",
    ),
    "zero inertia with mass": (
        bad(('ixx="1" iyy="1" izz="1"', 'ixx="0" iyy="0" izz="0"')),
        r"link 'base': inertia is not positive definite although the mass is 1",
    ),
    "indefinite inertia": (
        bad(
            ('<inertia ixx="1" iyy="1" izz="1" ixy="0"', '<inertia ixx="1" iyy="1" izz="1" ixy="2"')
        ),
        r"link 'base': inertia is not positive semi-definite",
    ),
    "triangle inequality": (
        bad(('ixx="1" iyy="1" izz="1"', 'ixx="1" iyy="1" izz="3"')),
        r"link 'base': inertia breaks the triangle inequality",
    ),
    "zero axis": (
        bad(("</joint>", '<axis xyz="0 0 0"/></joint>')),
        r"bad.urdf:1: joint 'hip': axis must be non-zero",
    ),
    "unknown parent link": (
        bad(('<parent link="base"/>', '<parent link="torso"/>')),
        r"joint 'hip': parent link 'torso' is not a link",
    ),
    "floating joint below the root": (
        bad(add=link("arm") + joint("free", "leg", "arm", "floating")),
        r"joint 'free': a floating joint is allowed only at the root link",
    ),
    "mimic of no joint": (
        bad(("</joint>", '<mimic joint="knee"/></joint>')),
        r"joint 'hip': mimics 'knee', which is not a joint",
    ),
    "no mass": (bad(('<mass value="1.0"/>', "")), r"link 'base': <inertial> needs <mass"),
    "no ixx": (bad(('ixx="1" ', "")), r"link 'base': <inertial> needs <inertia> with ixx"),
    "bad number": (
        bad(("</joint>", '<origin xyz="0 1"/></joint>')),
        r"joint 'hip': <origin xyz='0 1'> must be three finite numbers",
    ),
    "no limit": (
        bad(('<limit effort="1" velocity="2"/>', "")),
        r"joint 'hip': a revolute joint needs <limit effort='\.\.\.' velocity='\.\.\.'/>",
    ),
    "bad limit": (
        bad(('effort="1"', 'effort="strong"')),
        r"joint 'hip': <limit effort='strong'> must be a finite number",
    ),
    "no joint type": (bad((' type="revolute"', "")), r"joint 'hip': has no 'type' attribute"),
    "no child": (bad(('<child link="leg"/>', "")), r"joint 'hip': needs <child link="),
    "no robot name": (bad(('<robot name="r">', "<robot>")), r"bad.urdf: <robot> has no 'name'"),
    "not a robot": ("<model name='r'/>", r"bad.urdf: the root element is <model>, not <robot>"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_is_refused(tmp_path, case):
    text, message = BAD[case]
    with pytest.raises(UrdfError, match=message):
        load(write(tmp_path, text))


def test_bad_urdf_messages_carry_the_line(tmp_path):
    text = robot(*GOOD).replace("><", ">\n<")
    text = text.replace("</joint>", '<axis xyz="0 0 0"/>\n</joint>')
    line = next(i for i, t in enumerate(text.splitlines(), 1) if t.startswith("<joint"))
    with pytest.raises(UrdfError, match=rf"^bad.urdf:{line}: joint 'hip': axis must be non-zero$"):
        load(write(tmp_path, text))


def test_missing_file_and_bad_base(tmp_path):
    with pytest.raises(UrdfError, match=r"^ghost.urdf: no such file: .*ghost.urdf$"):
        load(tmp_path / "ghost.urdf")
    path = write(tmp_path, robot(*GOOD), "good.urdf")
    with pytest.raises(UrdfError, match=r"good.urdf: base must be 'floating' or 'fixed'"):
        load(path, base="wobbly")


def test_massless_links_and_point_masses(tmp_path):
    """A link without <inertial> or with zero mass and inertia is massless; a zero-inertia
    mass welded to a real body is a point mass, fine once merged (Pinocchio agrees)."""
    text = robot(
        link("base"),
        link("hollow", ""),
        link("dot", inertial(0.5, 'ixx="0" iyy="0" izz="0"')),
        link("ghost", inertial(0.0, 'ixx="0" iyy="0" izz="0"')),
        joint("j", "base", "hollow"),
        joint("weld", "base", "dot", "fixed", '<origin xyz="0 0 0.5"/>'),
        joint("k", "base", "ghost", "prismatic", '<axis xyz="1 1 0"/>'),
    )
    path = write(tmp_path, text, "mass.urdf")
    tree = load(path)
    assert [b.inertial.mass for b in tree.bodies] == [1.5, 0.0, 0.0]
    assert tree.bodies[0].inertial.com == pytest.approx((0.0, 0.0, 0.5 / 3), abs=1e-15)
    assert tree.bodies[2].axis == pytest.approx((2**-0.5, 2**-0.5, 0.0), abs=1e-15)
    assert_matches_pinocchio(tree, path)


def test_check_frames(tmp_path):
    tree = load(ROBOTS / REAL["solo12"])
    assert check_frames(tree, ["base_link", "FL_UPPER_LEG"]) == ("base_link", "FL_UPPER_LEG")
    with pytest.raises(UrdfError, match=r"solo12.urdf: frame 'FL_TOE': not a link of robot 'solo'"):
        check_frames(tree, ["FL_FOOT", "FL_TOE"])


def test_mimic_is_recorded(tmp_path):
    extra = '<mimic joint="hip" multiplier="2" offset="-0.25"/>'
    text = bad(add=link("foot") + joint("ankle", "leg", "foot", extra=extra))
    tree = load(write(tmp_path, text, "mimic.urdf"))
    assert tree.bodies[2].mimic == ("hip", 2.0, -0.25)
    assert tree.bodies[1].mimic is None
