"""autarep: the AUTAREP / ED-7220C 5-DOF arm of Ali et al. 2021, DC servo joints with LuGre joint friction.

Description
    Five revolute joints (waist, shoulder, elbow, wrist pitch, wrist roll) with the rigid-body
    dynamics of the paper's Eq. 1 (the sign typos of its Eq. 6 corrected)::

        M(q) q'' + C(q, q') q' + G(q) + T_f(q', z) = tau                       (Eq. 1)

    computed by Pinocchio (``pin``) from the robot description ``urdf/ed7220c.urdf`` (standard D-H
    of Fig. 2, the assumed link inertias of docs/autarep.md). M includes the reflected rotor inertia
    (armature) N_j^2 J_m of each geared motor, which dominates the link inertia (0.75 kg m^2 on
    joints 1-3 against about 0.4 kg m^2 of links at the shoulder). LuGre friction on every joint
    (Eq. 3-5, Table 1), through the shared kernel :mod:`plant_nodes.models.lugre` with exponent 1::

        T_f = sigma0 z + sigma1(v) z' + sigma2 v,  z' = v - sigma0 |v| z / g(v),
        g(v) = Fc + (Fs - Fc) exp(-|v / vs|),  sigma1(v) = sigma1            (the paper's)
                                                or sigma1 exp(-(v / vd)^2)   (``friction.sigma1_decay``)

    The decaying sigma1 is the passive variant (Canudas de Wit 1995): Table 1's sigma1 = 45.2
    exceeds the passivity bound sigma2 Fc / (Fs - Fc) = 6.7 N m s/rad, so with constant sigma1 the
    friction can return energy at speed.

    Actuation (``actuation.mode``):

    - ``torque`` (default): the command is the joint torque [N m]. It is saturated at what the
      motor, gear and H-bridge can give at the joint velocity v of the step's start: the armature
      current i = tau / (eta N Kt) is clipped to [-I_max, I_max] (the 5 A H-bridge) and to the
      voltage limit (+/-V - Kb N v) / R (supply less the Darlington drop); the clipped torque is
      held over the step and every clipped step is counted per joint.
    - ``pwm``: the command is the H-bridge duty d in [-1, 1] (clipped and counted); the motor is a
      DC motor with back-EMF, its electrical time constant L/R = 0.7 ms neglected::

          i = clip((d V - Kb N v) / R, -I_max, I_max),  tau = eta N Kt i

      evaluated at every integrator stage (the back-EMF is a strong electrical damping,
      eta Kt Kb N^2 / R = 84 N m s/rad on joints 1-3).

    With ``actuators.wrist_differential`` (the paper: "pitch and roll motions are controlled by two
    motors"), motors B and C drive the wrist through a bevel differential, pitch = (C + B) / 2,
    roll = (C - B) / 2 (the mapping is assumed, docs/autarep.md): the motors turn at B = pitch - roll,
    C = pitch + roll, the joint torques are pitch = tau_B + tau_C, roll = tau_C - tau_B, each motor has its
    own current and voltage limits, and both pitch and roll carry 2 N^2 Jm of armature. Torque commands
    stay joint torques; PWM duties 4 and 5 are then the duties of motors B and C. Off by default:
    independent wrist joints with one motor each.

    Joint limits (from the URDF) are inelastic hard stops: after each sub-step a joint past a limit
    is put back on it and its velocity into the stop is zeroed (the impulse on the other joints is
    neglected); no acceleration into a stop is integrated.

    Integration: classical RK4 on y = [q, v, z] with the command held over the control period, in
    ``integrator.substeps`` sub-steps, and more when the fastest bristle rate b = sigma0 |v| / g(v)
    would leave RK4's accurate range (``b h_sub > integrator.max_bristle_rate_step``). Why RK4 and
    not the exact bristle update: the friction state is coupled to the joint's acceleration through
    sigma1 z' and sigma0 z, so a split update costs accuracy for no gain at these speeds; the
    stiffness scales are b = 394 |v| s^-1 (sliding) and sigma1 / J <= 380 s^-1 (sticking, wrist),
    so b h = 0.39 at 1 rad/s and 1 ms, well inside RK4's stability bound 2.78. Verified against
    ``solve_ivp`` (Radau, rtol 1e-10) in ``tests/plant_nodes/test_autarep_model.py`` and
    ``docs/autarep.md`` "Verification".

Inputs
    u: five joint torques [N m] (``torque``) or five duties [-] (``pwm``), joint order of ``joints``.
Outputs
    :meth:`AutarepModel.truth`: per joint <joint> [rad], <joint>_velocity [rad/s],
    <joint>_acceleration [rad/s^2], <joint>_torque [N m] (applied), <joint>_current [A],
    <joint>_friction [N m], <joint>_bristle [rad]; tool_x/y/z [m] (world), tool_fx/fy/fz [m/s^2]
    (specific force in the tool frame, what an accelerometer there reads). Measured outputs:
    :class:`plant_nodes.sensors.autarep.AutarepSensors`.
States
    q [rad], v [rad/s], z [rad], five each: ``state`` = [q1..q5, v1..v5, z1..z5].
Parameters
    :class:`AutarepParams`, loaded from ``config/autarep.yaml`` (node ``autarep_plant``) by
    :func:`load_autarep_params`.
Sources
    K. Ali, A. Mehmood, I. Muhammad, S. Razzaq, J. Iqbal, "Control of an anthropomorphic manipulator
    using LuGre friction model - design and experimental validation", SV-JME 67(9), 2021, Eq. 1-6,
    Table 1, Fig. 2. Inertial, motor and gear data: emulator defaults (``docs/autarep.md``,
    "Parameter provenance").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pinocchio as pin
from numba import njit

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import load_parameters, param, positive
from msgs_bridge.share import package_share
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models import lugre, rigid_chain
from plant_nodes.models.lugre import LugreBranch, LugreParams
from plant_nodes.sensors.autarep import AutarepSensorParams

NODE_NAME = "autarep_plant"
CONFIG_NAME = "autarep.yaml"
N_JOINTS = 5
_GEOMETRY_TOLERANCE = 1e-9  # m: URDF forward kinematics against the D-H table


@dataclass(frozen=True)
class Geometry:
    """The paper's link lengths (Fig. 2); the URDF is checked against the D-H table built from them."""

    l1: float = positive("m", "L1, base height (d1)")
    l2: float = positive("m", "L2, upper arm (a2)")
    l3: float = positive("m", "L3, forearm (a3)")
    l4: float = positive("m", "L4, wrist to tool point (d5)")


@dataclass(frozen=True)
class Robot:
    """The robot description: URDF file, the joint and link names the plant expects in it."""

    urdf: str = param(doc="URDF file name in plant_nodes/urdf/, or an absolute path")
    joints: tuple[str, ...] = param(doc="the five actuated joints, in command order")
    links: tuple[str, ...] = param(doc="the five moving links, child of each joint")
    tool_frame: str = param(doc="frame at the tool point (accelerometer, tool position)")
    gravity: float = param(unit="m/s^2", doc="g along -z of the base frame", low=0.0)
    payload: float = param(unit="kg", doc="point mass at the tool frame (0-1 kg rated)", low=0.0)


@dataclass(frozen=True)
class Actuators:
    """DC servo motors, gears and the TIP142/TIP147 H-bridges (all defaults but the 5 A rating)."""

    mode: Literal["torque", "pwm"] = param(doc="command: joint torque [N m] or H-bridge duty [-]")
    wrist_differential: bool = param(doc="pitch and roll driven by two motors B, C through a bevel differential")
    gear_ratio: tuple[float, ...] = param(doc="N per joint (motor turns per joint turn)", low=0.0,
                                          low_exclusive=True)
    torque_constant: float = positive("N m/A", "Kt of every motor")
    back_emf_constant: float = positive("V s/rad", "Kb of every motor")
    resistance: float = positive("ohm", "Ra, armature resistance")
    rotor_inertia: float = param(unit="kg m^2", doc="Jm, rotor inertia; N^2 Jm is the armature", low=0.0)
    rotor_viscous: float = param(unit="N m s/rad", doc="bm at the motor; N^2 bm at the joint", low=0.0)
    efficiency: float = param(unit="1", doc="eta of the gear train (joint torque = eta N Kt i)", low=0.0,
                              high=1.0, low_exclusive=True)
    supply_voltage: float = positive("V", "H-bridge supply")
    bridge_drop: float = param(unit="V", doc="voltage lost in the H-bridge (two Darlingtons)", low=0.0)
    current_limit: float = positive("A", "H-bridge rating, |i| <= I_max")

    @property
    def drive_voltage(self) -> float:
        """Largest armature voltage [V]: supply less the bridge drop."""
        return self.supply_voltage - self.bridge_drop


@dataclass(frozen=True)
class Friction:
    """LuGre joint friction (Eq. 3-5, Table 1), the same set on every joint."""

    sigma0: float = positive("N m/rad", "bristle stiffness")
    sigma1: float = param(unit="N m s/rad", doc="bristle damping", low=0.0)
    sigma2: float = param(unit="N m s/rad", doc="viscous coefficient", low=0.0)
    static_torque: float = positive("N m", "Fs")
    coulomb_torque: float = positive("N m", "Fc")
    stribeck_velocity: float = positive("rad/s", "vs")
    sigma1_decay: bool = param(doc="passive variant sigma1(v) = sigma1 exp(-(v/vd)^2)")
    decay_velocity: float = positive("rad/s", "vd of the sigma1 decay")

    def as_lugre(self) -> LugreParams:
        """The shared kernel's parameters: symmetric, exponent 1 as Eq. 5."""
        branch = LugreBranch(static_force=self.static_torque, coulomb_force=self.coulomb_torque,
                             stribeck_velocity=self.stribeck_velocity, stribeck_exponent=1.0,
                             viscous=self.sigma2)
        return LugreParams(sigma0=self.sigma0, sigma1=self.sigma1, positive=branch, negative=branch)


@dataclass(frozen=True)
class Integrator:
    """Fixed-step RK4 with sub-steps (module docstring)."""

    substeps: int = param(unit="1", doc="RK4 sub-steps per call of step()", low=1)
    max_bristle_rate_step: float = positive("1", "largest sigma0 |v| h_sub / g(v) before more sub-steps")
    max_substeps: int = param(unit="1", doc="cap of the sub-steps of one call (then the bound is exceeded)",
                              low=1)


@dataclass(frozen=True)
class AutarepParams:
    """All parameters of the autarep plant (config/autarep.yaml)."""

    period: float = positive("s", "control period (not given in the paper; 1 ms)")
    geometry: Geometry
    robot: Robot
    actuators: Actuators
    friction: Friction
    integrator: Integrator
    sensors: AutarepSensorParams

    def __post_init__(self) -> None:
        for name in ("joints", "links"):
            values = getattr(self.robot, name)
            if len(values) != N_JOINTS or len(set(values)) != N_JOINTS:
                raise ParameterError(f"parameter 'robot.{name}' needs {N_JOINTS} distinct names, got {values!r}")
        if len(self.actuators.gear_ratio) != N_JOINTS:
            raise ParameterError(f"parameter 'actuators.gear_ratio' needs {N_JOINTS} values, "
                                 f"got {self.actuators.gear_ratio!r}")
        if self.friction.coulomb_torque > self.friction.static_torque:
            raise ParameterError(f"friction.coulomb_torque = {self.friction.coulomb_torque!r} exceeds "
                                 f"friction.static_torque = {self.friction.static_torque!r}")

    @property
    def armature(self) -> np.ndarray:
        """Reflected rotor inertia N^2 Jm per joint [kg m^2]; 2 N^2 Jm on pitch and roll with the differential
        (both motors turn with either joint: 1/2 Jm N^2 (wB^2 + wC^2) = N^2 Jm (pitch'^2 + roll'^2))."""
        out = np.array(self.actuators.gear_ratio) ** 2 * self.actuators.rotor_inertia
        if self.actuators.wrist_differential:
            out[3:5] *= 2.0
        return out

    @property
    def torque_per_amp(self) -> np.ndarray:
        """eta N Kt per joint [N m/A]."""
        a = self.actuators
        return a.efficiency * np.array(a.gear_ratio) * a.torque_constant

    @property
    def torque_limit(self) -> np.ndarray:
        """Stall torque at the current limit, eta N Kt I_max per joint [N m]."""
        return self.torque_per_amp * self.actuators.current_limit


def load_autarep_params(path: str | Path | None = None,
                        overrides: Mapping[str, Any] | None = None) -> AutarepParams:
    """Load :class:`AutarepParams` from ``path`` (default ``config/autarep.yaml``), node ``autarep_plant``.

    ``overrides`` maps dotted names (``"friction.sigma1_decay"``) to values.
    """
    return load_parameters(AutarepParams, default_config() if path is None else path, NODE_NAME,
                           overrides=overrides)


def default_config() -> Path:
    """The package's ``config/autarep.yaml``."""
    return package_share("plant_nodes") / "config" / CONFIG_NAME


def urdf_path(name: str) -> Path:
    """The URDF file ``name``: absolute, or in the package's ``urdf/`` directory."""
    path = Path(name)
    if not path.is_absolute():
        path = package_share("plant_nodes") / "urdf" / name
    if not path.is_file():
        raise ParameterError(f"parameter 'robot.urdf': no URDF file '{path}'")
    return path


def dh_table(g: Geometry) -> list[tuple[float, float, float, float]]:
    """(theta offset, d, a, alpha) of the five joints, standard D-H (docs/autarep.md, Parameter provenance)."""
    h = 0.5 * math.pi
    return [(0.0, g.l1, 0.0, -h), (0.0, 0.0, g.l2, 0.0), (0.0, 0.0, g.l3, 0.0), (-h, 0.0, 0.0, -h),
            (0.0, g.l4, 0.0, 0.0)]


def dh_tool_pose(g: Geometry, q: np.ndarray) -> np.ndarray:
    """4x4 pose of the tool frame in the base frame by the D-H product A1 ... A5."""
    pose = np.eye(4)
    for (offset, d, a, alpha), qi in zip(dh_table(g), q, strict=True):
        th = qi + offset
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(alpha), math.sin(alpha)
        pose = pose @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                                [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])
    return pose


def build_model(params: AutarepParams) -> tuple[pin.Model, int]:
    """Pinocchio model of the URDF with the plant's armature, gravity and payload; the tool frame id.

    Raises :class:`ParameterError` if the URDF lacks a joint, link or frame the config names, if its
    joints are not the five revolute ones in order, or if its kinematics differ from the D-H table.
    """
    robot = params.robot
    path = urdf_path(robot.urdf)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except Exception as exc:  # pinocchio raises ValueError/RuntimeError on a bad file
        raise ParameterError(f"URDF '{path}' cannot be parsed: {exc}") from None
    names = list(model.names)[1:]
    for joint in robot.joints:
        if joint not in names:
            raise ParameterError(f"URDF '{path}' has no joint '{joint}' named in robot.joints "
                                 f"(joints in the file: {', '.join(names) or 'none'})")
    if names != list(robot.joints) or model.nq != N_JOINTS:
        raise ParameterError(f"URDF '{path}' joints {names} must be exactly robot.joints {list(robot.joints)} "
                             "in that order (five revolute joints)")
    for link in (*robot.links, robot.tool_frame):
        if not model.existFrame(link):
            raise ParameterError(f"URDF '{path}' has no link or frame '{link}' named in robot.links/tool_frame")
    tool = model.getFrameId(robot.tool_frame)
    _check_geometry(model, tool, params.geometry, path)
    model.armature[:] = params.armature
    model.gravity.linear[:] = (0.0, 0.0, -robot.gravity)
    if robot.payload > 0.0:
        frame = model.frames[tool]
        payload = pin.Inertia.FromSphere(robot.payload, 0.0)
        model.appendBodyToJoint(frame.parentJoint, payload, frame.placement)
    return model, tool


def _check_geometry(model: pin.Model, tool: int, geometry: Geometry, path: Path) -> None:
    """Tool pose of the URDF against the D-H product at a few configurations."""
    data = model.createData()
    for q in (np.zeros(N_JOINTS), np.array([0.3, -0.7, 1.1, -0.4, 0.9]), np.array([-1.2, 0.4, -0.5, 1.3, -2.0])):
        pin.framesForwardKinematics(model, data, q)
        urdf_pose = data.oMf[tool].homogeneous
        err = float(np.max(np.abs(urdf_pose - dh_tool_pose(geometry, q))))
        if err > _GEOMETRY_TOLERANCE:
            raise ParameterError(f"URDF '{path}' kinematics differ from the D-H table of the geometry "
                                 f"parameters by {err:.3g} at q = {q.tolist()}")


# ---- compiled parts of one RK4 stage -------------------------------------------------------------
_TORQUE, _PWM = 0, 1
# rows of the per-joint parameter array and entries of the scalar one (few arguments: numba unboxes each)
_LO, _HI, _ROTOR_B, _KT_EFF, _KB_N, _NROWS = range(6)
_MODE, _DECAY_VD, _RES, _VOLTS, _IMAX, _DIFF, _SUBSTEPS, _MAX_SUBSTEPS, _RATE_STEP, _GRAVITY = range(10)
_NSCALARS = _GRAVITY + 3  # gravity is a 3-vector
# rows of the step's buffers: RK4 slopes k1-k4, state, stage state, state at the step's start (joint state
# vectors of 3 n); net torque, bristle rate, motor torque, held command, applied command, acceleration (n)
_K, _Y, _YS, _LAST, _NBUF = 0, 4, 5, 6, 7
_TAU_NET, _ZDOT, _TAU_MOTOR, _HELD, _APPLIED, _ACC, _NJW = range(7)
_OK, _NONFINITE_COMMAND, _DIVERGED = range(3)
_PITCH, _ROLL = 3, 4  # the wrist pair a bevel differential couples (actuators.wrist_differential)


@njit(cache=True)
def _motor_velocities(v: np.ndarray, n: int, diff: bool, out: np.ndarray) -> None:
    """Motor speeds in joint units: the joint's own, or for the wrist differential B = pitch - roll,
    C = pitch + roll (pitch = (C + B) / 2, roll = (C - B) / 2, assumed: docs/autarep.md)."""
    for j in range(n):
        out[j] = v[j]
    if diff:
        out[_PITCH], out[_ROLL] = v[_PITCH] - v[_ROLL], v[_PITCH] + v[_ROLL]


@njit(cache=True)
def _joint_torques(tau_m: np.ndarray, diff: bool) -> None:
    """Motor torques to joint torques in place: with the differential pitch = B + C, roll = C - B."""
    if diff:
        b, c = tau_m[_PITCH], tau_m[_ROLL]
        tau_m[_PITCH], tau_m[_ROLL] = b + c, c - b


@njit(cache=True)
def _net_torque(ys: np.ndarray, u: np.ndarray, lg: np.ndarray, pj: np.ndarray, sc: np.ndarray,
                w: np.ndarray) -> None:
    """Net joint torque w[0], bristle rate w[1] and motor torque w[2] at the stage state ``ys`` (Eq. 1-5)."""
    n = w.shape[1]
    mode, decay_vd = sc[_MODE], sc[_DECAY_VD]
    for j in range(n):
        v, z = ys[n + j], ys[2 * n + j]
        zd = lugre.bristle_rate(v, z, lg)
        s1 = lg[lugre.IDX_SIGMA1]
        if decay_vd > 0.0:
            s1 *= math.exp(-(v / decay_vd) ** 2)
        friction = lg[lugre.IDX_SIGMA0] * z + s1 * zd + lugre.viscous(v, lg) * v + pj[_ROTOR_B, j] * v
        w[0, j] = -friction
        w[1, j] = zd
    if mode == _PWM:  # duties per motor; the motor torques mapped to the joints
        diff = sc[_DIFF] > 0.0
        _motor_velocities(ys[n:2 * n], n, diff, w[2])
        for j in range(n):
            current = min(max((u[j] * sc[_VOLTS] - pj[_KB_N, j] * w[2, j]) / sc[_RES], -sc[_IMAX]), sc[_IMAX])
            w[2, j] = pj[_KT_EFF, j] * current
        _joint_torques(w[2], diff)
    else:
        for j in range(n):
            w[2, j] = u[j]
    for j in range(n):
        w[0, j] += w[2, j]


@njit(cache=True)
def _stage(y: np.ndarray, k: np.ndarray, i_prev: int, c: float, ys: np.ndarray, u: np.ndarray,
           lg: np.ndarray, pj: np.ndarray, sc: np.ndarray, w: np.ndarray) -> None:
    """ys = y + c k[i_prev], then :func:`_net_torque` at ys."""
    for i in range(y.shape[0]):
        ys[i] = y[i] + c * k[i_prev, i]
    _net_torque(ys, u, lg, pj, sc, w)


@njit(cache=True)
def _rate_and_stage(ys: np.ndarray, acc: np.ndarray, w: np.ndarray, pj: np.ndarray, k: np.ndarray, i_out: int,
                    y: np.ndarray, c_next: float, u: np.ndarray, lg: np.ndarray, sc: np.ndarray) -> None:
    """k[i_out] = [v, a, z'] (no acceleration into a hard stop); then the next stage at y + c_next k[i_out]."""
    n = acc.shape[0]
    for j in range(n):
        q, v, a = ys[j], ys[n + j], acc[j]
        if (q <= pj[_LO, j] and v <= 0.0 and a < 0.0) or (q >= pj[_HI, j] and v >= 0.0 and a > 0.0):
            a = 0.0
        k[i_out, j], k[i_out, n + j], k[i_out, 2 * n + j] = v, a, w[1, j]
    if c_next > 0.0:
        _stage(y, k, i_out, c_next, ys, u, lg, pj, sc, w)


@njit(cache=True)
def _rk4_update(y: np.ndarray, k: np.ndarray, h: float, pj: np.ndarray) -> bool:
    """y += h/6 (k1 + 2 k2 + 2 k3 + k4), then the hard stops; False if y became non-finite."""
    n = pj.shape[1]
    for i in range(y.shape[0]):
        y[i] += h / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
    for j in range(n):
        if y[j] <= pj[_LO, j]:
            y[j] = pj[_LO, j]
            y[n + j] = max(y[n + j], 0.0)
        elif y[j] >= pj[_HI, j]:
            y[j] = pj[_HI, j]
            y[n + j] = min(y[n + j], 0.0)
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    return True


@njit(cache=True)
def _max_bristle_rate(y: np.ndarray, lg: np.ndarray) -> float:
    """Largest sigma0 |v| / g(v) over the joints [1/s]."""
    n = y.shape[0] // 3
    b = 0.0
    for j in range(n):
        v = y[n + j]
        b = max(b, lg[lugre.IDX_SIGMA0] * abs(v) / lugre.stribeck(v, lg))
    return b


@njit(cache=True)
def _saturate_torque(u: np.ndarray, y: np.ndarray, pj: np.ndarray, sc: np.ndarray, out: np.ndarray) -> int:
    """Joint torque command clipped to each motor's current and voltage limits at the velocity in ``y``
    (through the wrist differential if on); a bit per joint whose torque was clipped."""
    n = u.shape[0]
    volts, res, i_max, diff = sc[_VOLTS], sc[_RES], sc[_IMAX], sc[_DIFF] > 0.0
    omega = np.empty(n)
    _motor_velocities(y[n:2 * n], n, diff, omega)
    for j in range(n):
        out[j] = u[j]
    if diff:  # motor torques B = (pitch - roll) / 2, C = (pitch + roll) / 2
        out[_PITCH], out[_ROLL] = 0.5 * (u[_PITCH] - u[_ROLL]), 0.5 * (u[_PITCH] + u[_ROLL])
    for j in range(n):
        i_hi = min(i_max, (volts - pj[_KB_N, j] * omega[j]) / res)
        i_lo = max(-i_max, (-volts - pj[_KB_N, j] * omega[j]) / res)
        out[j] = pj[_KT_EFF, j] * min(max(out[j] / pj[_KT_EFF, j], i_lo), i_hi)
    _joint_torques(out, diff)
    flags = 0
    for j in range(n):
        if out[j] != u[j]:
            flags |= 1 << j
    return flags


@njit(cache=True)
def _apply_command(u: np.ndarray, buf: np.ndarray, jw: np.ndarray, clamped: np.ndarray, pj: np.ndarray,
                   sc: np.ndarray) -> bool:
    """Held command as the drive applies it (clipped duties, or torques within the motor limits at the step's
    start velocity), clipped joints counted; False (nothing changed) for a non-finite command."""
    n = u.shape[0]
    for j in range(n):
        if not math.isfinite(u[j]):
            return False
    held = jw[_HELD]
    if sc[_MODE] == _PWM:
        for j in range(n):
            held[j] = min(max(u[j], -1.0), 1.0)
            if held[j] != u[j]:
                clamped[j] += 1
    else:
        flags = _saturate_torque(u, buf[_Y], pj, sc, held)
        for j in range(n):
            clamped[j] += (flags >> j) & 1
    for j in range(n):
        jw[_APPLIED, j] = held[j]
    return True


@njit(cache=True)
def _advance(u: np.ndarray, h: float, buf: np.ndarray, jw: np.ndarray, clamped: np.ndarray, lg: np.ndarray,
             pj: np.ndarray, sc: np.ndarray, chain: np.ndarray, work: np.ndarray) -> int:
    """One call of :meth:`AutarepModel.step`, compiled: the command applied, the sub-steps chosen, RK4 with
    four stages of Eq. 1-5 and the hard stops. _NONFINITE_COMMAND, _DIVERGED (the state restored, the
    non-finite one left in the stage row) or _OK."""
    if not _apply_command(u, buf, jw, clamped, pj, sc):
        return _NONFINITE_COMMAND
    y, k, ys, last = buf[_Y], buf[_K:_K + 4], buf[_YS], buf[_LAST]
    w, held, acc = jw[_TAU_NET:_TAU_MOTOR + 1], jw[_HELD], jw[_ACC]
    n = y.shape[0] // 3
    substeps = int(sc[_SUBSTEPS])
    rate = _max_bristle_rate(y, lg)
    m = min(max(substeps, math.ceil(rate * h / sc[_RATE_STEP])), max(substeps, int(sc[_MAX_SUBSTEPS])))
    hs = h / m
    gravity = sc[_GRAVITY:_GRAVITY + 3]
    for i in range(y.shape[0]):
        last[i] = y[i]
    for _ in range(m):
        _stage(y, k, 0, 0.0, ys, held, lg, pj, sc, w)
        for i in range(4):
            c_next = 0.5 * hs if i < 2 else (hs if i == 2 else 0.0)
            rigid_chain.forward_dynamics(chain, gravity, ys[:n], ys[n:2 * n], w[0], work, acc)
            _rate_and_stage(ys, acc, w, pj, k, i, y, c_next, held, lg, sc)
        if not _rk4_update(y, k, hs, pj):
            for i in range(y.shape[0]):
                ys[i] = y[i]
                y[i] = last[i]
            return _DIVERGED
    return _OK


# ---- the model -----------------------------------------------------------------------------------
class AutarepModel:
    """The autarep plant: ``reset``, ``step(u, h)``, ``state``, ``truth()``, ``derivatives``; deterministic."""

    def __init__(self, params: AutarepParams) -> None:
        """Model of ``params`` (see :func:`load_autarep_params`), reset to q = 0 at rest."""
        self.params = params
        self.model, self.tool_frame = build_model(params)
        self.data = self.model.createData()
        self.joints = params.robot.joints
        self.lower = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model.upperPositionLimit, dtype=float)
        act, fr = params.actuators, params.friction
        self._lg = fr.as_lugre().as_array()
        gear = np.array(act.gear_ratio, dtype=float)
        n = N_JOINTS
        self._pj = np.zeros((_NROWS, n))
        self._pj[_LO], self._pj[_HI] = self.lower, self.upper
        self._pj[_ROTOR_B] = gear ** 2 * act.rotor_viscous
        self._pj[_KT_EFF] = params.torque_per_amp
        self._pj[_KB_N] = act.back_emf_constant * gear
        self._sc = np.zeros(_NSCALARS)
        self._sc[_MODE] = _PWM if act.mode == "pwm" else _TORQUE
        self._sc[_DECAY_VD] = fr.decay_velocity if fr.sigma1_decay else 0.0
        self._sc[[_RES, _VOLTS, _IMAX]] = act.resistance, act.drive_voltage, act.current_limit
        self._sc[_DIFF] = 1.0 if act.wrist_differential else 0.0
        integ = params.integrator
        self._sc[[_SUBSTEPS, _MAX_SUBSTEPS, _RATE_STEP]] = (integ.substeps, integ.max_substeps,
                                                             integ.max_bristle_rate_step)
        # the rigid-body dynamics of the URDF (armature, gravity, payload) packed for the compiled step
        self._chain, self._sc[_GRAVITY:_GRAVITY + 3] = rigid_chain.pack_chain(self.model)
        self._work = rigid_chain.new_work(n)
        self._buf = np.zeros((_NBUF, 3 * n))  # layout _K.._LAST
        self._jw = np.zeros((_NJW, n))  # layout _TAU_NET.._ACC
        self._y = self._buf[_Y]
        self._u = self._jw[_HELD]
        self._applied = self._jw[_APPLIED]
        signals = ("", "_velocity", "_acceleration", "_torque", "_current", "_friction", "_bristle")
        self._truth_keys = [j + suffix for suffix in signals for j in self.joints]
        self._truth_keys += ["tool_x", "tool_y", "tool_z", "tool_fx", "tool_fy", "tool_fz"]
        self.clamped = np.zeros(n, dtype=np.int64)  # clipped steps per joint since the reset
        self.steps = 0
        self._t = 0.0
        self.reset()
        self._compile()

    def _compile(self) -> None:
        """Run the compiled kernels once on scratch copies: numba compiles on the first call, seconds with a
        cold cache, which must fall in the plant's construction, not in a lock-step run's first period."""
        _advance(np.zeros(N_JOINTS), self.params.period, self._buf.copy(), self._jw.copy(), self.clamped.copy(),
                 self._lg, self._pj, self._sc, self._chain, self._work.copy())
        self.truth()

    # -- the plant protocol --
    def reset(self, x0: Any = 0.0, v0: Any = 0.0) -> None:
        """At ``x0`` [rad] (one value for all joints or five) with velocity ``v0`` [rad/s], z = 0, t = 0."""
        q = np.broadcast_to(np.asarray(x0, dtype=float), (N_JOINTS,)).copy()
        v = np.broadcast_to(np.asarray(v0, dtype=float), (N_JOINTS,)).copy()
        bad = [f"{j} = {qi!r}" for j, qi, lo, hi in zip(self.joints, q, self.lower, self.upper, strict=True)
               if not lo <= qi <= hi]
        if bad or not np.all(np.isfinite(v)):
            raise ValueError(f"initial state outside the joint limits or non-finite: {', '.join(bad) or v}")
        self._y[:] = 0.0
        self._y[:N_JOINTS], self._y[N_JOINTS:2 * N_JOINTS] = q, v
        self._u[:] = 0.0
        self._applied[:] = 0.0
        self.clamped[:] = 0
        self.steps = 0
        self._t = 0.0

    def set_state(self, state: np.ndarray) -> None:
        """Put the plant in the state [q1..q5 [rad], v1..v5 [rad/s], z1..z5 [rad]] without a reset.

        For prediction-error identification (:mod:`rig_experiments.identification`): a simulation
        re-initialised from measurements at the start of each window. Time, the held command and the
        clipping counters go on as they were.
        """
        s = np.asarray(state, dtype=float)
        if s.shape != (3 * N_JOINTS,) or not np.all(np.isfinite(s)):
            raise ValueError(f"state must be {3 * N_JOINTS} finite numbers [q, v, z], got {state!r}")
        q = s[:N_JOINTS]
        if np.any(q < self.lower) or np.any(q > self.upper):
            raise ValueError(f"state {s.tolist()}: joint angles outside the limits [{self.lower.tolist()}, "
                             f"{self.upper.tolist()}]")
        self._y[:] = s

    def step(self, u: np.ndarray, h: float) -> np.ndarray:
        """Advance by ``h`` [s] with the command ``u`` (5 torques [N m] or duties) held; returns it as applied.

        A torque beyond what the drive can give, or a duty outside [-1, 1], is clipped and counted in
        :attr:`clamped`. Raises :class:`CommandError` for a command of the wrong length, a non-finite
        value or a bad step, :class:`PlantDivergedError` if the state becomes non-finite.
        """
        u = np.asarray(u, dtype=float)
        if u.shape != (N_JOINTS,):
            raise CommandError(f"autarep command must be {N_JOINTS} values ({', '.join(self.joints)}), "
                               f"got shape {u.shape}")
        if not (h > 0.0 and math.isfinite(h)):
            raise CommandError(f"step h = {h!r} s must be positive and finite")
        code = _advance(u, h, self._buf, self._jw, self.clamped, self._lg, self._pj, self._sc, self._chain,
                        self._work)
        if code == _NONFINITE_COMMAND:
            raise CommandError(f"autarep command must be finite, got {u.tolist()}")
        if code == _DIVERGED:
            raise PlantDivergedError(f"autarep plant diverged at t = {self._t:.6f} s: state "
                                     f"{self._buf[_YS].tolist()}, command {self._u.tolist()}")
        self._t += h
        self.steps += 1
        return self._applied.copy()

    @property
    def state(self) -> np.ndarray:
        """Copy of the state [q1..q5 [rad], v1..v5 [rad/s], z1..z5 [rad]]."""
        return self._y.copy()

    @property
    def t(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._t

    @property
    def command(self) -> np.ndarray:
        """The command held over the last step, as applied (torques [N m] or duties)."""
        return self._u.copy()

    def _stage_torques(self, state: np.ndarray, u: np.ndarray, mode: float | None = None) -> np.ndarray:
        """[net torque, bristle rate, motor torque] per joint at ``state`` for the applied command ``u``."""
        w = np.zeros((3, N_JOINTS))
        sc = self._sc.copy()
        if mode is not None:
            sc[_MODE] = mode
        _net_torque(np.asarray(state, dtype=float), np.asarray(u, dtype=float), self._lg, self._pj, sc, w)
        return w

    def derivatives(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Right-hand side d/dt [q, v, z] at ``state`` for the command ``u`` as applied (no clipping).

        Hard stops are not part of it (a reference solution stays inside the limits). The accelerations are
        Pinocchio's ABA, not the compiled dynamics of :meth:`step`: a reference solution built on it checks those.
        """
        s = np.asarray(state, dtype=float)
        w = self._stage_torques(s, u)
        acc = pin.aba(self.model, self.data, s[:N_JOINTS], s[N_JOINTS:2 * N_JOINTS], w[0])
        return np.concatenate([s[N_JOINTS:2 * N_JOINTS], acc, w[1]])

    def friction_torque(self, state: np.ndarray) -> np.ndarray:
        """LuGre friction torque T_f per joint [N m] at ``state`` (Eq. 3, with the sigma1 option)."""
        return -self._stage_torques(state, np.zeros(N_JOINTS), _TORQUE)[0]

    def motor_torque(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Joint torque of the motors [N m] at ``state`` for the applied command ``u``."""
        return self._stage_torques(state, u)[2]

    def energy(self, state: np.ndarray) -> float:
        """Kinetic (links and rotors) plus potential energy [J] at ``state``."""
        s = np.asarray(state, dtype=float)
        q, v = s[:N_JOINTS], s[N_JOINTS:2 * N_JOINTS]
        upper = pin.crba(self.model, self.data, q)  # Pinocchio fills the upper triangle only
        mass = np.triu(upper) + np.triu(upper, 1).T
        kinetic = 0.5 * float(v @ mass @ v)
        return kinetic + float(pin.computePotentialEnergy(self.model, self.data, q))

    def tool_signals(self, state: np.ndarray, acc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool position [m] (base frame) and specific force [m/s^2] in the tool frame (a - g, rotated)."""
        s = np.asarray(state, dtype=float)
        q, v = s[:N_JOINTS], s[N_JOINTS:2 * N_JOINTS]
        pin.forwardKinematics(self.model, self.data, q, v, acc)
        pin.updateFramePlacement(self.model, self.data, self.tool_frame)
        pose = self.data.oMf[self.tool_frame]
        a_local = pin.getFrameClassicalAcceleration(self.model, self.data, self.tool_frame, pin.LOCAL).linear
        g_local = pose.rotation.T @ self.model.gravity.linear
        return pose.translation.copy(), a_local - g_local

    def truth(self) -> dict[str, float]:
        """True signals (module docstring "Outputs") at the current state with the held command."""
        s = self._y
        w = self._stage_torques(s, self._u)  # one evaluation: net torque, bristle rate, motor torque
        acc = np.empty(N_JOINTS)  # the integrator's dynamics (equal to pin.aba to rounding)
        rigid_chain.forward_dynamics(self._chain, self._sc[_GRAVITY:_GRAVITY + 3], s[:N_JOINTS],
                                     s[N_JOINTS:2 * N_JOINTS], w[0], self._work, acc)
        tau = w[2]
        friction = tau - w[0]
        tau_motor = tau.copy()
        if self.params.actuators.wrist_differential:  # the currents of motors B and C in the pitch, roll slots
            tau_motor[3:5] = 0.5 * (tau[3] - tau[4]), 0.5 * (tau[3] + tau[4])
        current = tau_motor / self._pj[_KT_EFF]
        values = np.concatenate([s[:N_JOINTS], s[N_JOINTS:2 * N_JOINTS], acc, tau, current, friction,
                                 s[2 * N_JOINTS:], *self.tool_signals(s, acc)]).tolist()
        return dict(zip(self._truth_keys, values, strict=True))
