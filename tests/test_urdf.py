"""Specification of basketbro_edu.urdf: the URDF that pinocchio and yourdfpy load is the same arm as Arm."""

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from hypothesis import given, settings
from hypothesis import strategies as st

from basketbro_edu import Arm
from basketbro_edu.arm import JOINT_NAMES
from basketbro_edu.urdf import TIP_FRAME, to_urdf, write_urdf

CUSTOM = Arm(q_min=[-1.0, -2.0, 0.5, -2.5], q_max=[2.0, 2.5, 1.5, 0.3], qdot_max=[1.0, 2.0, 0.5, 3.0],
             home=[0.0, -1.0, 1.0, -1.0])
ARMS = {"free": Arm(), "locked": Arm(lock_prismatic=True), "custom": CUSTOM}
UNIT = st.tuples(*[st.floats(0.0, 1.0)] * 4).map(np.array)


@pytest.fixture(scope="module", params=list(ARMS))
def loaded(request, tmp_path_factory):
    """(arm, pinocchio model, its data, the tip frame id, yourdfpy robot) for one arm, read from a file."""
    arm = ARMS[request.param]
    path = write_urdf(arm, tmp_path_factory.mktemp("urdf") / f"{request.param}.urdf")
    model = pin.buildModelFromUrdf(str(path))
    robot = yourdfpy.URDF.load(str(path), load_meshes=False)
    return arm, model, model.createData(), model.getFrameId(TIP_FRAME, pin.FrameType.BODY), robot


def moving(arm, q):
    """The entries of q a loader sees: all four, or pan, tilt, elbow when d is a fixed joint."""
    return np.asarray(q)[arm.active]


def random_q(arm, unit):
    return arm.q_min + unit * (arm.q_max - arm.q_min)


def test_the_loaders_see_the_joints_and_limits_of_the_arm(loaded):
    arm, model, _, _, robot = loaded
    names = [JOINT_NAMES[i] for i in arm.active]
    assert list(model.names)[1:] == names and model.nq == len(names)
    np.testing.assert_array_equal(model.lowerPositionLimit, arm.q_min[arm.active])
    np.testing.assert_array_equal(model.upperPositionLimit, arm.q_max[arm.active])
    np.testing.assert_array_equal(model.velocityLimit, arm.qdot_max[arm.active])
    assert robot.actuated_joint_names == names
    for i in arm.active:
        limit = robot.joint_map[JOINT_NAMES[i]].limit
        assert (limit.lower, limit.upper, limit.velocity) == (arm.q_min[i], arm.q_max[i], arm.qdot_max[i])
    assert robot.joint_map["d"].type == ("fixed" if arm.lock_prismatic else "prismatic")


@settings(max_examples=40, deadline=None)
@given(unit=UNIT)
def test_pinocchio_fk_and_jacobian_equal_the_arm(loaded, unit):
    arm, model, data, tip, _ = loaded
    q = random_q(arm, unit)
    pin.forwardKinematics(model, data, moving(arm, q))
    pin.updateFramePlacement(model, data, tip)
    np.testing.assert_allclose(data.oMf[tip].translation, arm.fk(q), rtol=0, atol=1e-12)
    J = pin.computeFrameJacobian(model, data, moving(arm, q), tip, pin.LOCAL_WORLD_ALIGNED)[:3]
    np.testing.assert_allclose(J, arm.active_jacobian(q), rtol=0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(unit=UNIT)
def test_yourdfpy_fk_equals_the_arm(loaded, unit):
    arm, _, _, _, robot = loaded
    q = random_q(arm, unit)
    # update_cfg skips a configuration close (np.allclose) to the previous one: start from another.
    robot.update_cfg(moving(arm, q) + 1.0)
    robot.update_cfg(moving(arm, q))
    np.testing.assert_allclose(robot.get_transform(TIP_FRAME)[:3, 3], arm.fk(q), rtol=0, atol=1e-12)


def test_the_text_and_bad_arguments():
    text = to_urdf(Arm(), name="shooter")
    assert text.startswith('<?xml version="1.0"?>\n<robot name="shooter">') and text.endswith("</robot>\n")
    assert text.count("<joint ") == 5 and text.count('type="prismatic"') == 1
    with pytest.raises(ValueError, match="^arm must be"):
        to_urdf("free")
    with pytest.raises(ValueError, match="^name must be"):
        to_urdf(Arm(), name='a"b')
    with pytest.raises(ValueError, match="^path must be"):
        write_urdf(Arm(), None)
