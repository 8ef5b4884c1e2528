"""The autarep plant: integration against a tight reference, energy, Stribeck curve, drive limits, URDF checks."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError
from plant_nodes.models import lugre
from plant_nodes.models.autarep import (
    AutarepModel,
    AutarepParams,
    default_config,
    dh_tool_pose,
    load_autarep_params,
    urdf_path,
)

H = 0.001
# sigma0 z <= 1e-9 * |q|: the friction is negligible and the bristle rate sigma0 |v| / g(v) tiny
FRICTIONLESS = {"friction.static_torque": 1e3, "friction.coulomb_torque": 1e3, "friction.sigma0": 1e-9,
                "friction.sigma1": 0.0, "friction.sigma2": 0.0}


@pytest.fixture(scope="module")
def params() -> AutarepParams:
    return load_autarep_params()


@pytest.fixture(scope="module")
def model(params: AutarepParams) -> AutarepModel:
    return AutarepModel(params)


def gravity_torque(m: AutarepModel, q: np.ndarray) -> np.ndarray:
    return pin.computeGeneralizedGravity(m.model, m.model.createData(), q)


def mixed_torques(m: AutarepModel, q0: np.ndarray, t: float) -> np.ndarray:
    """Gravity hold plus +/-12 N m (joints 1-3) and +/-10 N m (wrist) sines: every joint slides, reverses, sticks."""
    amp = np.array([12.0, 12.0, 12.0, 10.0, 10.0])
    freq = np.array([1.5, 1.1, 2.0, 2.5, 3.0])
    return gravity_torque(m, q0) + amp * np.sin(2 * math.pi * freq * t)


@pytest.mark.parametrize(("substeps", "q_tol", "v_tol"), [(1, 5e-6, 1.5e-3), (4, 2e-7, 1e-4)])
def test_rk4_matches_a_tight_reference_solution(substeps: int, q_tol: float, v_tol: float) -> None:
    """1 ms RK4 against DOP853 (rtol 1e-10; Radau agrees to 1e-9) on the same held commands, 0.6 s of
    stick, slip and reversal on every joint. Measured (docs/autarep.md): 1 sub-step 1.7e-6 rad, 5.6e-4 rad/s;
    4 sub-steps 6.7e-8 rad, 2.9e-5 rad/s."""
    model = AutarepModel(load_autarep_params(overrides={"integrator.substeps": substeps}))
    q0 = np.array([0.2, -0.6, 0.8, -0.3, 0.5])
    model.reset(q0)
    y = model.state
    ref_q, ours, max_v = [], [], 0.0
    for k in range(600):
        model.step(mixed_torques(model, q0, k * H), H)
        u = model.command
        sol = solve_ivp(lambda _t, s, u=u: model.derivatives(s, u), (0.0, H), y, method="DOP853", rtol=1e-10,
                        atol=1e-12)
        y = sol.y[:, -1]
        ref_q.append(y.copy())
        ours.append(model.state)
        max_v = max(max_v, float(np.max(np.abs(y[5:10]))))
    ref, got = np.array(ref_q), np.array(ours)
    assert max_v > 0.3  # the joints really slide (several vs), and they stayed off the stops:
    assert np.all((ref[:, :5] > model.lower + 1e-3) & (ref[:, :5] < model.upper - 1e-3))
    assert np.max(np.abs(got[:, :5] - ref[:, :5])) < q_tol  # rad; an encoder count is 3.6e-4 rad
    assert np.max(np.abs(got[:, 5:10] - ref[:, 5:10])) < v_tol  # rad/s
    assert np.max(np.abs(got[:, 10:] - ref[:, 10:])) < q_tol  # rad (bristle)


@pytest.mark.parametrize("differential", [False, True])
def test_energy_is_conserved_without_friction_and_torque(differential: bool) -> None:
    """Zero torque and no friction: M, C and G conserve kinetic + potential energy. The supply is raised so
    that the drive's back-EMF limit (a zero-torque command cannot be met above no-load speed) stays out."""
    m = AutarepModel(load_autarep_params(overrides={**FRICTIONLESS, "actuators.supply_voltage": 1e4,
                                                    "actuators.wrist_differential": differential}))
    m.reset(np.array([0.0, -1.2, 0.6, 0.3, 0.0]), np.array([0.6, 0.3, -0.5, 1.0, 2.0]))
    e0 = m.energy(m.state)
    energies = []
    for _ in range(500):
        m.step(np.zeros(5), H)
        energies.append(m.energy(m.state))
    q = m.state[:5]
    assert np.all((q > m.lower) & (q < m.upper))
    assert abs(e0) > 0.5
    assert np.max(np.abs(np.array(energies) - e0)) < 1e-6 * max(1.0, abs(e0))


def test_friction_only_removes_energy_with_zero_torque_and_no_gravity() -> None:
    m = AutarepModel(load_autarep_params(overrides={"robot.gravity": 0.0, "friction.sigma1_decay": True}))
    m.reset(np.zeros(5), np.array([0.5, -0.4, 0.3, 0.8, -0.9]))
    energies = [m.energy(m.state)]
    for _ in range(300):
        m.step(np.zeros(5), H)
        energies.append(m.energy(m.state) + 0.5 * m.params.friction.sigma0 * float(m.state[10:] @ m.state[10:]))
    assert energies[-1] < 0.05 * energies[0]
    assert np.all(np.diff(energies) < 1e-9)  # kinetic + bristle energy never grows (passive sigma1(v))


@pytest.mark.parametrize("torque", [9.5, 20.0])
def test_steady_sliding_friction_is_the_stribeck_curve(torque: float) -> None:
    """A constant torque above Fs on the waist and the wrist roll (no gravity on them): at steady sliding the
    friction is g(v) + sigma2 v and balances the applied torque (20 N m: what the back-EMF leaves of it)."""
    m = AutarepModel(load_autarep_params(overrides={"robot.gravity": 0.0}))
    lg = m.params.friction.as_lugre().as_array()
    m.reset(np.array([m.lower[0] + 0.01, 0.0, 0.0, 0.0, m.lower[4] + 0.01]))  # room to slide to the other stop
    u = np.array([torque, 0.0, 0.0, 0.0, torque])
    for _ in range(1500):
        m.step(u, H)
    v1 = m.state[5:10].copy()
    applied = m.step(u, H)
    truth = m.truth()
    for joint, j in (("waist", 0), ("wrist_roll", 4)):
        v = truth[f"{joint}_velocity"]
        assert v > 2 * m.params.friction.stribeck_velocity
        assert abs(m.state[5 + j] - v1[j]) < 1e-8  # steady
        assert truth[f"{joint}_friction"] == pytest.approx(lugre.steady_state_force(v, lg), abs=1e-6)
        assert truth[f"{joint}_friction"] == pytest.approx(applied[j], abs=1e-4)
    assert m.state[0] < m.upper[0] and m.state[4] < m.upper[4]
    assert m.clamped[0] > 0  # both torques exceed what the back-EMF leaves at the steady speed


def test_torque_beyond_the_drive_is_clamped_and_counted(model: AutarepModel, params: AutarepParams) -> None:
    model.reset(0.0)
    applied = model.step(np.array([100.0, 0.0, -100.0, 30.0, 0.0]), H)
    assert_allclose(applied[[0, 2, 3]], [56.25, -56.25, 22.5])
    assert model.clamped.tolist() == [1, 0, 1, 1, 0]
    assert_allclose(params.torque_limit, [56.25, 56.25, 56.25, 22.5, 22.5])


def test_back_emf_limits_the_torque_at_speed(params: AutarepParams) -> None:
    m = AutarepModel(params)
    m.reset(0.0, np.array([0.8, 0.0, 0.0, 0.0, 0.0]))
    applied = m.step(np.array([50.0, 0.0, 0.0, 0.0, 0.0]), H)
    a = params.actuators
    current = (a.drive_voltage - a.back_emf_constant * 500.0 * 0.8) / a.resistance  # 1.33 A at 0.8 rad/s
    assert applied[0] == pytest.approx(params.torque_per_amp[0] * current)


def test_pwm_mode_drives_through_the_motor_model() -> None:
    m = AutarepModel(load_autarep_params(overrides={"actuators.mode": "pwm", "robot.gravity": 0.0}))
    m.reset(0.0)
    m.step(np.array([1.0, 0.0, 0.0, 0.0, -2.0]), H)
    assert m.clamped.tolist() == [0, 0, 0, 0, 1]  # duty -2 clipped to -1
    for _ in range(3000):
        m.step(np.array([1.0, 0.0, 0.0, 0.0, 0.0]), H)
    truth, p = m.truth(), m.params
    v = truth["waist_velocity"]
    a = p.actuators
    current = (a.drive_voltage - a.back_emf_constant * 500.0 * v) / a.resistance
    assert truth["waist_current"] == pytest.approx(current, rel=1e-9)
    assert 0.3 < v < a.drive_voltage / (a.back_emf_constant * 500.0)  # slower than no-load: friction
    assert truth["waist_torque"] == pytest.approx(truth["waist_friction"], abs=1e-5)


def test_hard_stop_holds_the_arm_falling_under_gravity(model: AutarepModel) -> None:
    model.reset(0.0)
    for _ in range(3000):
        model.step(np.zeros(5), H)  # no torque: the shoulder's 9.6 N m gravity load beats Fs = 8.9 N m
    assert model.state[1] == model.upper[1]
    assert model.state[6] == 0.0


def test_bad_commands_are_rejected(model: AutarepModel) -> None:
    with pytest.raises(CommandError, match="5 values"):
        model.step(np.zeros(4), H)
    with pytest.raises(CommandError, match="finite"):
        model.step(np.array([0.0, math.nan, 0.0, 0.0, 0.0]), H)
    with pytest.raises(ValueError, match="shoulder"):
        model.reset(np.array([0.0, 1.0, 0.0, 0.0, 0.0]))


def test_urdf_reproduces_the_dh_table(model: AutarepModel, params: AutarepParams) -> None:
    q = np.array([0.4, -0.9, 0.7, 0.2, -1.1])
    data = model.model.createData()
    pin.framesForwardKinematics(model.model, data, q)
    assert_allclose(data.oMf[model.tool_frame].homogeneous, dh_tool_pose(params.geometry, q), atol=1e-12)
    assert_allclose(params.armature, [0.75, 0.75, 0.75, 0.12, 0.12])
    lengths = params.geometry
    assert math.hypot(*dh_tool_pose(lengths, np.zeros(5))[:3, 3] - [0, 0, lengths.l1]) == pytest.approx(
        lengths.l2 + lengths.l3 + lengths.l4)


def _edited_urdf(tmp_path: Path, old: str, new: str) -> str:
    text = urdf_path("ed7220c.urdf").read_text()
    assert old in text
    out = tmp_path / "edited.urdf"
    out.write_text(text.replace(old, new))
    return str(out)


def test_urdf_missing_a_joint_or_link_or_with_other_lengths_is_a_clear_error(tmp_path: Path) -> None:
    renamed = _edited_urdf(tmp_path, 'joint name="elbow"', 'joint name="knee"')
    with pytest.raises(ParameterError, match="no joint 'elbow'"):
        AutarepModel(load_autarep_params(overrides={"robot.urdf": renamed}))
    with pytest.raises(ParameterError, match="no link or frame 'link9'"):
        AutarepModel(load_autarep_params(overrides={"robot.links": ["link1", "link2", "link3", "link4", "link9"]}))
    longer = _edited_urdf(tmp_path, '<origin xyz="0.22 0 0" rpy="0 0 -1.5707963267948966"/>',
                          '<origin xyz="0.25 0 0" rpy="0 0 -1.5707963267948966"/>')
    with pytest.raises(ParameterError, match="D-H table"):
        AutarepModel(load_autarep_params(overrides={"robot.urdf": longer}))
    with pytest.raises(ParameterError, match="no URDF file"):
        AutarepModel(load_autarep_params(overrides={"robot.urdf": "missing.urdf"}))


def test_parameters_need_five_joints_and_every_key() -> None:
    with pytest.raises(ParameterError, match="gear_ratio"):
        load_autarep_params(overrides={"actuators.gear_ratio": [500.0, 500.0]})
    with pytest.raises(ParameterError, match="sigma0"):
        load_autarep_params(overrides={"friction.sigma0": -1.0})
    assert default_config().name == "autarep.yaml"


def test_payload_adds_gravity_load_at_the_tool() -> None:
    light = AutarepModel(load_autarep_params())
    heavy = AutarepModel(load_autarep_params(overrides={"robot.payload": 1.0}))
    q = np.zeros(5)
    extra = gravity_torque(heavy, q) - gravity_torque(light, q)
    assert extra[1] == pytest.approx(-9.81 * (0.22 + 0.22 + 0.155), rel=1e-9)  # 1 kg at the 0.595 m reach


def test_urdf_is_installed_with_the_package_for_robot_state_publisher() -> None:
    package = Path(__file__).resolve().parents[2] / "ros_ws" / "src" / "plant_nodes"
    assert '("share/" + PACKAGE + "/urdf", glob("urdf/*.urdf"))' in (package / "setup.py").read_text()
    text = (package / "urdf" / "ed7220c.urdf").read_text()
    assert text.count("<visual>") == 5 and text.count('type="revolute"') == 5  # RViz draws every link


def test_wrist_differential_shares_two_motors_between_pitch_and_roll() -> None:
    plain = load_autarep_params()
    params = load_autarep_params(overrides={"actuators.wrist_differential": True})
    assert_allclose(params.armature, [0.75, 0.75, 0.75, 0.24, 0.24])  # both motors turn with either joint
    m = AutarepModel(params)
    m.reset(0.0)
    applied = m.step(np.array([0.0, 0.0, 0.0, 40.0, 0.0]), H)  # 20 N m on each motor: within 22.5
    assert_allclose(applied[3:], [40.0, 0.0]) and m.clamped[3:].tolist() == [0, 0]
    applied = m.step(np.array([0.0, 0.0, 0.0, 40.0, 10.0]), H)  # motor C would need 25 N m: clipped to 22.5
    assert_allclose(applied[3:], [15.0 + 22.5, 22.5 - 15.0])
    assert m.clamped[3:].tolist() == [1, 1]
    truth = m.truth()
    assert truth["wrist_roll_current"] == pytest.approx(5.0)  # motor C at its limit
    independent = AutarepModel(plain)
    independent.reset(0.0)
    assert_allclose(independent.step(np.array([0.0, 0.0, 0.0, 40.0, 0.0]), H)[3:], [22.5, 0.0])
    pwm = AutarepModel(load_autarep_params(overrides={"actuators.wrist_differential": True,
                                                      "actuators.mode": "pwm"}))
    pwm.reset(0.0)
    pwm.step(np.array([0.0, 0.0, 0.0, 1.0, 1.0]), H)  # both motors forward: pure pitch at 2 x 22.5 N m
    tau = pwm.motor_torque(np.zeros(15), np.array([0.0, 0.0, 0.0, 1.0, 1.0]))
    assert_allclose(tau[3:], [45.0, 0.0])
    tau = pwm.motor_torque(np.zeros(15), np.array([0.0, 0.0, 0.0, -1.0, 1.0]))
    assert_allclose(tau[3:], [0.0, 45.0])  # B back, C forward: pure roll


@pytest.mark.parametrize("overrides", [{}, {"robot.payload": 0.7}, {"actuators.wrist_differential": True}])
def test_compiled_dynamics_equal_pinocchios_aba(overrides: dict) -> None:
    """The step's compiled CRBA + RNEA (plant_nodes.models.rigid_chain) gives Pinocchio's ABA accelerations
    to rounding at random states, with the payload and the differential's armature."""
    from plant_nodes.models.rigid_chain import forward_dynamics, new_work, pack_chain

    model = AutarepModel(load_autarep_params(overrides=overrides))
    chain, gravity = pack_chain(model.model)
    work, out = new_work(5), np.zeros(5)
    rng = np.random.default_rng(7)
    for _ in range(100):
        q, v, tau = rng.uniform(-2.0, 2.0, 5), rng.uniform(-3.0, 3.0, 5), rng.uniform(-30.0, 30.0, 5)
        forward_dynamics(chain, gravity, q, v, tau, work, out)
        reference = pin.aba(model.model, model.data, q, v, tau)
        assert np.abs(out - reference).max() <= 1e-12 * np.abs(reference).max()


def test_compiled_dynamics_need_a_serial_chain_of_revolute_joints() -> None:
    from plant_nodes.models.rigid_chain import pack_chain

    slide = pin.Model()
    slide.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide")
    with pytest.raises(ParameterError, match=r"joint 'slide' is a JointModelPX.*revolute"):
        pack_chain(slide)
    branch = pin.Model()
    first = branch.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "first")
    branch.addJoint(first, pin.JointModelRZ(), pin.SE3.Identity(), "second")
    branch.addJoint(first, pin.JointModelRZ(), pin.SE3.Identity(), "third")
    with pytest.raises(ParameterError, match="joint 'third' is not the child of joint 'second'"):
        pack_chain(branch)


def test_set_state_continues_a_trajectory_exactly(params: AutarepParams) -> None:
    """A window re-initialised at a recorded state (identification) goes on as the uninterrupted run did."""
    a, b = AutarepModel(params), AutarepModel(params)
    q0 = np.array([0.2, -0.5, 0.4, 0.1, -0.3])
    a.reset(q0)
    for k in range(400):
        a.step(mixed_torques(a, q0, k * H), H)
    middle = a.state
    assert np.all(middle[10:] != 0.0)  # the bristles are deflected: set_state must carry them
    for k in range(400, 600):
        a.step(mixed_torques(a, q0, k * H), H)
    b.set_state(middle)
    assert_allclose(b.state, middle, rtol=0, atol=0)
    for k in range(400, 600):
        b.step(mixed_torques(b, q0, k * H), H)
    assert_allclose(b.state, a.state, rtol=0, atol=1e-15)


def test_set_state_refuses_a_bad_state(model: AutarepModel) -> None:
    with pytest.raises(ValueError, match="15 finite numbers"):
        model.set_state(np.zeros(14))
    with pytest.raises(ValueError, match="15 finite numbers"):
        model.set_state(np.full(15, math.nan))
    outside = np.zeros(15)
    outside[1] = 1.0  # the shoulder's upper limit is 0.61 rad
    with pytest.raises(ValueError, match="outside the limits"):
        model.set_state(outside)
