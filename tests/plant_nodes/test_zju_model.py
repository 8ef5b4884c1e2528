"""The zju plant: integration against a tight reference, physical invariants, end stops, parameters."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose, assert_array_equal
from scipy import signal
from scipy.integrate import solve_ivp

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import read_yaml
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models import lugre
from plant_nodes.models.zju import ZjuModel, ZjuParams, default_config, flow_constant, load_zju_params

PS, PATM, NULL, HALF = 7e5, 1e5, 5.0, 0.25
PBAL = 0.8077 * PS
SPOOL = {"valve.spool_dynamics": True}  # the MPYE's spool loop on (off by default, as in the paper)
Command = Callable[[float], np.ndarray]


@pytest.fixture(scope="module")
def params() -> ZjuParams:
    return load_zju_params()


def mixed_run(t: float) -> np.ndarray:
    """2 s: null, +/-0.4 V steps, null, then a 1.5 Hz sine of 0.5 V; the piston stays off the stops."""
    if t < 0.05 or 0.45 <= t < 0.6:
        du = 0.0
    elif t < 0.25:
        du = 0.4
    elif t < 0.45:
        du = -0.4
    else:
        du = 0.5 * math.sin(2 * math.pi * 1.5 * (t - 0.6)) - 0.05
    return np.array([NULL + du])


def fast_run(t: float) -> np.ndarray:
    """Full opening both ways (over 1 m/s), a stop 5 mm short of the A-end stop, then 6.5 V away from it."""
    return np.array([10.0 if t < 0.08 else 0.0 if t < 0.16 else NULL if t < 0.3 else 6.5])


def blocked_run(t: float) -> np.ndarray:
    """Piston held at the A-end stop by FL = 400 N (chamber A is V01 only); valve at 0 / 10 / 5.3 / 2 V."""
    return np.array([(0.0, 10.0, 5.3, 2.0)[int(t / 0.05) % 4]])


def full_state(model: ZjuModel) -> np.ndarray:
    """The public state, with the spool position and rate appended when the spool dynamics are on."""
    if model.params.valve.spool_dynamics:
        return np.concatenate([model.state, model.spool])
    return model.state


def simulate(model: ZjuModel, command: Command, duration: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """Step ``model`` at its period; the states (with the spool when on) and the held commands."""
    h = model.params.period
    states, commands = [full_state(model)], []
    for i in range(round(duration / h)):
        u = command(i * h)
        model.step(u, h)
        states.append(full_state(model))
        commands.append(u)
    return np.array(states), commands


def reference(model: ZjuModel, start: np.ndarray, commands: list[np.ndarray], method: str) -> np.ndarray:
    """solve_ivp (``method``, rtol 1e-9) on model.derivatives over the same held-input intervals."""
    h = model.params.period
    atol = np.array([1e-12, 1e-10, 1e-5, 1e-5, 1e-13, 1e-9, 1e-6])[:len(start)]
    out, s = [start], start
    for i, u in enumerate(commands):
        sol = solve_ivp(lambda t, y, u=u: model.derivatives(y, u), (i * h, (i + 1) * h), s,
                        method=method, rtol=1e-9, atol=atol)
        s = sol.y[:, -1]
        out.append(s)
    return np.array(out)


@pytest.mark.parametrize(("command", "x0", "pa", "pb", "duration", "method"), [
    (mixed_run, 0.0, None, None, 2.0, "LSODA"),
    (fast_run, -0.2, 3e5, 3e5, 0.5, "LSODA"),
    (blocked_run, -HALF, 2e5, 6e5, 0.4, "Radau"),
])
def test_matches_a_tight_reference_at_the_control_period(
        params: ZjuParams, command: Command, x0: float, pa: float | None, pb: float | None,
        duration: float, method: str) -> None:
    if command is blocked_run:
        params = load_zju_params(overrides={"load.external_force": 400.0})  # > ps A: never leaves the stop
    model = ZjuModel(params)
    model.reset(x0, pa, pb)
    states, commands = simulate(model, command, duration)
    ref = reference(model, states[0], commands, method)
    if command is not blocked_run:
        assert np.abs(states[:, 0]).max() < HALF - 1e-3  # the reference knows no end stops
    assert_allclose(states[:, 0], ref[:, 0], rtol=0, atol=1e-6)
    assert_allclose(states[:, 2:4], ref[:, 2:4], rtol=0, atol=100.0)


def test_with_the_spool_on_it_matches_a_tight_reference() -> None:
    """The fast run's full openings both ways (0.3 s) with the spool loop in the state: RK4 against LSODA."""
    model = ZjuModel(load_zju_params(overrides=SPOOL))
    model.reset(-0.2, 3e5, 3e5)
    states, commands = simulate(model, fast_run, 0.3)
    ref = reference(model, states[0], commands, "LSODA")
    assert np.abs(states[:, 0]).max() < HALF - 1e-3 and np.abs(states[:, 1]).max() > 0.5
    assert_allclose(states[:, 0], ref[:, 0], rtol=0, atol=1e-6)
    assert_allclose(states[:, 2:4], ref[:, 2:4], rtol=0, atol=100.0)
    assert_allclose(states[:, 5], ref[:, 5], rtol=0, atol=1e-5)  # the spool [V]: RK4 at 125 us, 2e-6 V


def test_the_spool_is_the_valves_second_order_loop_at_its_critical_frequency() -> None:
    """valve.spool_*: the spool follows a held command exactly as wn^2 / (s^2 + 2 zeta wn s + wn^2) does.

    That model's -3 dB frequency is 1.01 fn (the MPYE's "critical frequency", about 100 Hz for the
    1/8 size) and a full 0-to-10 V step crosses 90 % after 4.2 ms (the valve's 4-5 ms step response
    time); docs/zju.md "Spool dynamics".
    """
    params = load_zju_params(overrides=SPOOL)
    wn, zeta = 2 * math.pi * params.valve.spool_frequency, params.valve.spool_damping
    spool_tf = ([wn * wn], [1.0, 2 * zeta * wn, wn * wn])
    w3 = wn * math.sqrt(1 - 2 * zeta**2 + math.sqrt((1 - 2 * zeta**2) ** 2 + 1))
    assert signal.bode(spool_tf, w=[w3])[1][0] == pytest.approx(-3.01, abs=0.01)
    assert 90.0 <= w3 / (2 * math.pi) <= 125.0
    # the model's spool against the exact zero-order-hold discretisation, 0.1 ms steps
    h, model = 1e-4, ZjuModel(params)
    model.reset(0.0)
    t = h * np.arange(600)
    u = np.where(t < 0.02, 10.0, NULL + 2.0 * np.sin(2 * math.pi * params.valve.spool_frequency * t))
    seen = []
    for uk in u:
        model.step(np.array([uk]), h)
        seen.append(model.spool[0])
    expected = signal.dlsim(signal.cont2discrete(signal.tf2ss(*spool_tf), h, "zoh"), np.append(u - NULL, 0.0))[1]
    assert_allclose(np.array(seen) - NULL, expected[1:, 0], rtol=0, atol=1e-4)  # seen[k]: after u[k]
    # steady sine at fn: gain 1 / (2 zeta) (-2.9 dB), lag 90 degrees (+ the hold's h / 2)
    late = t >= 0.04
    gain = np.ptp(np.array(seen)[late]) / np.ptp(u[late])
    assert gain == pytest.approx(1 / (2 * zeta), rel=0.01)
    # the full step's 90 % time
    fine = ZjuModel(params)
    fine.reset(0.0)
    rise = []
    for _ in range(1000):  # 10 ms: past the overshoot's peak at pi / (wn sqrt(1 - zeta^2)) = 7 ms
        fine.step(np.array([10.0]), 1e-5)
        rise.append(fine.spool[0])
    t90 = 1e-5 * (1 + int(np.argmax((np.array(rise) - NULL) / (10.0 - NULL) >= 0.9)))
    assert 4.0e-3 <= t90 <= 5.0e-3
    assert max(rise) == pytest.approx(10.0 + 5.0 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-3)


def test_with_the_spool_off_it_is_where_the_command_put_it(params: ZjuParams) -> None:
    model = ZjuModel(params)
    assert_array_equal(model.spool, [NULL, 0.0])
    model.step(np.array([7.5]), params.period)
    assert_array_equal(model.spool, [7.5, 0.0])
    assert model.truth()["spool"] == 7.5
    with pytest.raises(ValueError, match="spool_dynamics"):
        model.derivatives(np.zeros(7), np.array([NULL]))


def test_null_valve_with_the_piston_held_settles_at_pbal(params: ZjuParams) -> None:
    """The leakage paths alone bring both chambers to the paper's pbal = 0.8077 ps, from either side."""
    model = ZjuModel(load_zju_params(overrides={"load.external_force": 400.0}))
    model.reset(-HALF, 1.5e5, 6.8e5)  # held at the A-end stop by FL = 400 N > ps A
    states, _ = simulate(model, lambda t: np.array([NULL]), 40.0)
    assert np.all(states[:, 0] == -HALF) and np.all(states[:, 1] == 0.0)
    assert states[:, 2:4].min() >= PATM and states[:, 2:4].max() <= PS
    assert_allclose(states[-1, 2:4], [PBAL, PBAL], rtol=2e-4)
    at_pbal = ZjuModel(params)  # pbal is an equilibrium: reset's default stays put
    at_pbal.reset(0.1)
    for _ in range(300):
        at_pbal.step(np.array([NULL]), params.period)
    assert_allclose(at_pbal.state[[0, 1, 4]], [0.1, 0.0, 0.0], rtol=0, atol=1e-9)
    assert_allclose(at_pbal.state[2:4], [PBAL, PBAL], rtol=1e-6)


def test_charged_chamber_approaches_ps_and_never_exceeds_it(params: ZjuParams) -> None:
    model = ZjuModel(load_zju_params(overrides={"valve.leakage_area_exhaust": 0.0}))
    model.reset(HALF, PATM, PATM)  # chamber A charges and holds the piston at the B-end stop
    states, _ = simulate(model, lambda t: np.array([10.0]), 1.0)
    pa = states[:, 2]
    assert np.all(np.diff(pa) >= -1e-6) and pa.max() <= PS
    # Above pbal the polytropic law makes TA > Ts, so the chamber loses heat to the barrel for ever
    # and settles where the inflow's enthalpy balances it: 180 Pa below ps (docs/zju.md).
    assert_allclose(pa[-1], PS, rtol=5e-4)
    assert np.all(states[:, 0] == HALF)
    leaky = ZjuModel(params)  # with the exhaust leak the chamber settles a little below ps
    leaky.reset(HALF, PATM, PATM)
    pa = simulate(leaky, lambda t: np.array([10.0]), 1.0)[0][:, 2]
    assert pa.max() <= PS and PS - 2e3 < pa[-1] < PS
    assert simulate(leaky, lambda t: np.array([0.0]), 1.0)[0][:, 2].min() >= PATM


@pytest.mark.parametrize("overrides", [{}, SPOOL])
@pytest.mark.parametrize(("u", "stop"), [(10.0, HALF), (0.0, -HALF)])
def test_driving_hard_into_an_end_stop(params: ZjuParams, u: float, stop: float, overrides: dict) -> None:
    model = ZjuModel(load_zju_params(overrides=overrides))
    model.reset(0.0)
    states, _ = simulate(model, lambda t: np.array([u]), 1.0)
    assert np.all(np.isfinite(states))
    assert states[:, 0].min() >= -HALF and states[:, 0].max() <= HALF
    assert np.abs(states[:, 1]).max() > 0.5  # it hit the stop at speed
    assert_allclose(states[-1, :2], [stop, 0.0], rtol=0, atol=0)
    assert_allclose(model.spool[0], u, rtol=0, atol=1e-9)  # settled spool, unit static gain
    assert states[:, 2:4].min() > PATM * 0.9 and states[:, 2:4].max() < PS * 1.1
    assert np.abs(states[:, 4]).max() <= params.friction.alpha_s * (1 + 1e-12)


@pytest.mark.parametrize("overrides", [{}, SPOOL])
def test_chamber_energy_balance_and_the_mass_of_the_polytropic_closure(overrides: dict) -> None:
    """U = pV / (gamma - 1) changes by enthalpy in - work + heat (round-off); the mass is closure-limited."""
    model = ZjuModel(load_zju_params(overrides=overrides))
    model.reset(0.0)
    start = model.state
    simulate(model, mixed_run, 1.0)
    end = model.state
    energy = lambda s: np.array(model.volumes(s[0])) * s[2:4] / 0.4  # noqa: E731
    balance = model.enthalpy_in - model.boundary_work + model.heat_in
    assert np.abs(model.valve_mass).min() > 1e-5 and np.abs(model.heat_in).min() > 1e-3
    assert_allclose(energy(end) - energy(start), balance, rtol=1e-10, atol=1e-9)
    mass = lambda s: np.array(model.volumes(s[0])) * s[2:4] / (287.0 * np.array(model.temperatures(*s[2:4])))  # noqa: E731
    assert_allclose(mass(end) - mass(start), model.valve_mass, rtol=0.15)  # Eq. 3 is not a mass balance


def test_steady_sliding_friction_is_the_stribeck_curve_plus_viscous(params: ZjuParams) -> None:
    model = ZjuModel(params)
    model.reset(-0.2)
    for _ in range(150):
        model.step(np.array([6.0]), params.period)
    truth = model.truth()
    v = truth["velocity"]
    assert 0.05 < v < 1.0 and truth["position"] < 0.2
    f = params.friction
    g = f.alpha_c + (f.alpha_s - f.alpha_c) * math.exp(-((v / f.stribeck_velocity) ** 2))
    assert_allclose(truth["friction"], f.sigma0 * g + f.sigma2 * v, rtol=2e-3)
    assert_allclose(truth["friction"], lugre.steady_state_force(v, model._lg), rtol=2e-3)


def test_pre_sliding_displacement_is_force_over_sigma0(params: ZjuParams) -> None:
    """A small push sticks: the bristles carry it (z = F / sigma0) and the piston moves about as far.

    The step of FL rings the underdamped bristle spring (zeta 0.19), and LuGre lets the piston slip
    a little during each swing (z' < x' for z != 0), so x exceeds F / sigma0 by about 9 % at 2 N
    and by 2x at 20 N; z balances the push to within the pneumatic spring's 1 %.
    """
    force = 2.0  # N towards +x (FL = -2 N), far below Fc = 48 N; chambers at pbal, valve at null
    model = ZjuModel(load_zju_params(overrides={"load.external_force": -force}))
    model.reset(0.0)
    simulate(model, lambda t: np.array([NULL]), 0.3)
    x, v, z = model.state[0], model.state[1], model.state[4]
    assert_allclose(z, force / params.friction.sigma0, rtol=0.02)
    assert_allclose(x, force / params.friction.sigma0, rtol=0.15)
    assert abs(v) < 1e-6


def test_load_mass_and_external_force_are_run_options(params: ZjuParams) -> None:
    heavy = load_zju_params(overrides={"load.mass": 5.04})
    assert heavy.load.mass == 5.04
    light_model, heavy_model = ZjuModel(params), ZjuModel(heavy)
    for model in (light_model, heavy_model):
        model.reset(0.0)
        simulate(model, lambda t: np.array([6.0]), 0.05)
    assert heavy_model.state[1] < light_model.state[1]
    pushed = ZjuModel(load_zju_params(overrides={"load.external_force": 100.0}))
    pushed.reset(0.0)  # FL = 100 N > stiction: the piston slides towards -x at null
    simulate(pushed, lambda t: np.array([NULL]), 0.05)
    assert pushed.state[1] < -0.01


def test_steps_are_deterministic_and_reset_restarts(params: ZjuParams) -> None:
    a, b = ZjuModel(params), ZjuModel(params)
    runs = []
    for model in (a, b, a):
        model.reset(0.0, 4e5, 5e5)
        runs.append(simulate(model, mixed_run, 0.5)[0])
    assert_array_equal(runs[0], runs[1])
    assert_array_equal(runs[0], runs[2])
    assert a.t == pytest.approx(0.5, abs=params.period)


def test_commands_are_clamped_and_checked(params: ZjuParams) -> None:
    model = ZjuModel(params)
    assert_array_equal(model.step(np.array([12.0]), params.period), [10.0])
    assert_array_equal(model.step(np.array([-3.0]), params.period), [0.0])
    assert_array_equal(model.step(np.array([4.2]), params.period), [4.2])
    for bad in (np.array([np.nan]), np.array([np.inf]), np.array([5.0, 5.0])):
        with pytest.raises(CommandError):
            model.step(bad, params.period)
    with pytest.raises(CommandError):
        model.step(np.array([5.0]), -1.0)
    with pytest.raises(ValueError, match="x0"):
        model.reset(0.3)


def test_divergence_raises_a_named_error(params: ZjuParams) -> None:
    """A far too long sub-step on a tiny chamber makes RK4 unstable: the model says so."""
    model = ZjuModel(load_zju_params(overrides={"integrator.max_substep": 0.01,
                                                "cylinder.dead_volume_a": 1e-9}))
    model.reset(-HALF, PATM, PS)
    with pytest.raises(PlantDivergedError, match="diverged"):
        for _ in range(100):
            model.step(np.array([10.0]), 0.01)
    assert np.all(np.isfinite(model.state))  # the last good state is kept


def _write(tmp_path: Path, edit: Callable[[dict], None]) -> Path:
    document = read_yaml(default_config())
    edit(document["zju_plant"]["ros__parameters"])
    path = tmp_path / "zju.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize(("edit", "name"), [
    (lambda p: p["pneumatics"].update(supply_pressure=0.9e5), "pneumatics.supply_pressure"),
    (lambda p: p["load"].update(mass=0.0), "load.mass"),
    (lambda p: p["load"].update(mass=-1.88), "load.mass"),
    (lambda p: p["load"].pop("mass"), "load.mass"),
    (lambda p: p["valve"].update(null_voltage=11.0), "valve.null_voltage"),
    (lambda p: p["valve"].update(laminar_ratio=0.2), "valve.laminar_ratio"),
    (lambda p: p["friction"].update(alpha_c=3e-4), "friction.alpha_c"),
    (lambda p: p["valve"].update(spool_frequency=0.0), "valve.spool_frequency"),
    (lambda p: p["valve"].pop("spool_damping"), "valve.spool_damping"),
    (lambda p: p["sensors"]["pressure"].update(adc_bits=16.5), "sensors.pressure.adc_bits"),
])
def test_bad_parameters_are_named(tmp_path: Path, edit: Callable[[dict], None], name: str) -> None:
    with pytest.raises(ParameterError, match=name.replace(".", r"\.")):
        load_zju_params(_write(tmp_path, edit))


def test_defaults_are_the_papers(params: ZjuParams) -> None:
    assert params.period == 0.001 and params.load.mass == 1.88 and params.load.external_force == 0.0
    assert params.pneumatics.supply_pressure == PS and params.pneumatics.atmospheric_pressure == PATM
    assert params.balance_pressure == pytest.approx(PBAL)
    assert flow_constant(1.4, 287.0) == pytest.approx(0.0404, abs=5e-5)  # Eq. 8 as printed
    lg = params.friction.as_lugre()
    assert lg.positive.coulomb_force == pytest.approx(48.0) and lg.positive.static_force == pytest.approx(64.0)
    assert not params.sensors.noise and not params.sensors.calibration_error
    assert not params.valve.spool_dynamics  # the paper neglects the spool (S2); scenario "rig_spool" has it


def test_set_state_puts_the_plant_in_a_state_and_steps_on_from_it_as_from_that_state_reached(
        params: ZjuParams) -> None:
    reached = ZjuModel(params)
    reached.reset(-0.05, 5.0e5, 4.0e5)
    for _ in range(200):
        reached.step(np.array([6.5]), params.period)
    assert abs(reached.state[1]) > 0.01 and reached.state[4] != 0.0  # sliding, bristles deflected
    placed = ZjuModel(params)
    placed.set_state(reached.state)
    assert_allclose(placed.state, reached.state, rtol=1e-15)
    for model in (reached, placed):
        for _ in range(50):
            model.step(np.array([3.0]), params.period)
    assert_allclose(placed.state, reached.state, rtol=1e-9, atol=1e-12)
    for bad in ([0.1, 0.0, 5e5, 4e5], [0.3, 0.0, 5e5, 4e5, 0.0], [0.1, 0.0, -1.0, 4e5, 0.0],
                [0.1, 0.0, 5e5, 0.0, 0.0], [0.1, np.nan, 5e5, 4e5, 0.0]):
        with pytest.raises(ValueError, match="state"):
            placed.set_state(np.array(bad))
