"""The arm as a URDF robot description, for ROS / RViz, pinocchio, pybullet or yourdfpy.

The chain is the one ``basketbro_edu.symbolic.chain()`` multiplies out::

    T(q) = Rz(theta_pan) Ry(-theta_tilt) Tx(1 + d) Ry(-theta_elbow) Tx(1)

written as URDF joints, base to tip (axis in the child link's frame, origin in the parent's)::

    theta_pan     revolute   axis +z   at the base
    theta_tilt    revolute   axis -y   at the shoulder, on the pan axis (about -y: tilt raises the arm)
    d             prismatic  axis +x   1 m out along the upper arm: the retracted upper arm
    theta_elbow   revolute   axis -y   at the end of the extension
    tip_mount     fixed                1 m out along the lower arm: the tip link

Links: ``base``, ``pan``, ``upper_arm``, ``slide``, ``lower_arm`` and ``tip``; the ``tip`` link's origin is
the point ``Arm.fk`` returns. Each moving joint carries the arm's position limits (``q_min``, ``q_max``) and
velocity limits (``qdot_max``); the arm has no actuator model, so ``effort`` is written as 0 (URDF requires
the attribute). With the prismatic joint locked, ``d`` is a ``fixed`` joint at its limit 0: loaders then
see three degrees of freedom (pan, tilt, elbow), as ``Arm.active`` does, instead of a prismatic joint with
an empty range, which some tools refuse. The links carry simple cylinders as visuals so RViz shows the
arm; they have no inertia (kinematics only).

>>> from basketbro_edu import Arm
>>> text = to_urdf(Arm(lock_prismatic=True))
>>> '<joint name="d" type="fixed">' in text, text.count('type="revolute"')
(True, 3)
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

from ._checks import as_arm
from .arm import JOINT_NAMES, LOWER_ARM, UPPER_ARM

#: Radius of the drawn links, m (visual only).
LINK_RADIUS = 0.05
#: The link names, base to tip.
LINKS = ("base", "pan", "upper_arm", "slide", "lower_arm", "tip")
#: The name of the frame at the tip, the point ``Arm.fk`` returns.
TIP_FRAME = "tip"

_MINUS_Y = "0 -1 0"


def _number(value):
    """A float written so it reads back to the same double (repr is the shortest round-trip form)."""
    return repr(float(value))


def _link(name, length=0.0):
    """A link with, if ``length`` > 0, a cylinder along its x axis from its origin (visual only)."""
    if length <= 0.0:
        return f'  <link name="{name}"/>'
    half = _number(0.5 * length)
    return (f'  <link name="{name}">\n'
            f'    <visual>\n'
            f'      <origin xyz="{half} 0 0" rpy="0 1.5707963267948966 0"/>\n'
            f'      <geometry><cylinder radius="{_number(LINK_RADIUS)}" length="{_number(length)}"/></geometry>\n'
            f'    </visual>\n'
            f'  </link>')


def _joint(name, kind, parent, child, x=0.0, axis=None, limits=None):
    lines = [f'  <joint name="{name}" type="{kind}">',
             f'    <parent link="{parent}"/>',
             f'    <child link="{child}"/>',
             f'    <origin xyz="{_number(x)} 0 0" rpy="0 0 0"/>']
    if axis is not None:
        lines.append(f'    <axis xyz="{axis}"/>')
    if limits is not None:
        lower, upper, velocity = (_number(v) for v in limits)
        lines.append(f'    <limit lower="{lower}" upper="{upper}" velocity="{velocity}" effort="0"/>')
    lines.append('  </joint>')
    return "\n".join(lines)


def to_urdf(arm, name="basketbro"):
    """The URDF text (a ``str``) of ``arm``: its chain, position and velocity limits, free or locked.

    ``name`` is the robot's name in the file. Limits are written with full double precision, so a loader
    reads back exactly ``arm.q_min``, ``arm.q_max`` and ``arm.qdot_max``.

    >>> from basketbro_edu import Arm
    >>> print(to_urdf(Arm()).splitlines()[1])
    <robot name="basketbro">
    >>> '<limit lower="0.0" upper="3.0" velocity="4.0" effort="0"/>' in to_urdf(Arm())
    True
    """
    arm = as_arm(arm)
    if not isinstance(name, str) or not name or quoteattr(name) != f'"{name}"':
        raise ValueError(f"name must be a non-empty robot name without quotes or markup, got {name!r}")

    def limits(i):
        return arm.q_min[i], arm.q_max[i], arm.qdot_max[i]

    pan, tilt, d, elbow = JOINT_NAMES
    base, pan_link, upper, slide, lower, tip = LINKS
    parts = ['<?xml version="1.0"?>', f'<robot name="{name}">',
             _link(base), _link(pan_link), _link(upper, UPPER_ARM), _link(slide), _link(lower, LOWER_ARM),
             _link(tip),
             _joint(pan, "revolute", base, pan_link, axis="0 0 1", limits=limits(0)),
             _joint(tilt, "revolute", pan_link, upper, axis=_MINUS_Y, limits=limits(1))]
    if arm.lock_prismatic:
        parts.append(_joint(d, "fixed", upper, slide, x=UPPER_ARM))
    else:
        parts.append(_joint(d, "prismatic", upper, slide, x=UPPER_ARM, axis="1 0 0", limits=limits(2)))
    parts += [_joint(elbow, "revolute", slide, lower, axis=_MINUS_Y, limits=limits(3)),
              _joint("tip_mount", "fixed", lower, tip, x=LOWER_ARM),
              '</robot>', '']
    return "\n".join(parts)


def write_urdf(arm, path, name="basketbro"):
    """Write ``to_urdf(arm, name)`` to ``path`` (a ``.urdf`` file) and return the path as a ``Path``."""
    if not isinstance(path, (str, Path)) or not str(path):
        raise ValueError(f"path must be a file path (str or pathlib.Path), got {path!r}")
    path = Path(path)
    text = to_urdf(arm, name)
    path.write_text(text, encoding="utf-8")
    return path
