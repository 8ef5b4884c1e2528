"""The hust plant: integration against a tight reference, physical invariants, end stops, parameters."""

from __future__ import annotations

import copy
import math
import pickle
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose, assert_array_equal

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import read_yaml
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models import lugre
from plant_nodes.models.hust import (
    METHODS,
    PAIRS,
    HustModel,
    HustParams,
    damping_interval,
    default_config,
    load_hust_params,
    stability_function,
)
from plant_nodes.verification.hust import OpenLoopRun, open_loop_runs, reference, simulate

PS, PATM, NULL = 5e5, 1e5, 2.5


@pytest.fixture(scope="module", params=METHODS)
def params(request: pytest.FixtureRequest) -> HustParams:
    """The default parameters with each integrator (``integrator.method``): every test holds for all."""
    return load_hust_params(overrides={"integrator.method": request.param})


def with_method(params: HustParams, overrides: dict[str, float]) -> HustParams:
    """Default parameters with ``overrides``, integrated by the method of ``params``."""
    return load_hust_params(overrides={"integrator.method": params.integrator.method, **overrides})


DEFAULTS = load_hust_params()
RUNS = {run.name: run for run in open_loop_runs(DEFAULTS)}
mixed_run = RUNS["mixed"].command


@pytest.mark.parametrize("run", RUNS.values(), ids=RUNS.keys())
def test_matches_a_tight_reference_at_the_control_period(params: HustParams, run: OpenLoopRun) -> None:
    model = HustModel(params)
    model.reset(run.x0, run.p1, run.p2)
    states, commands = simulate(model, run.command, run.duration)
    ref = reference(model, states[0], [(u, params.period) for u in commands])
    assert 0.0 < states[:, 0].min() or run.name == "blocked"  # the other runs stay off the stops
    assert_allclose(states[:, 0], ref[:, 0], rtol=0, atol=1e-6)
    assert_allclose(states[:, 2:4], ref[:, 2:4], rtol=0, atol=100.0)


def test_pressures_hold_with_valves_at_null_and_the_piston_held(params: HustParams) -> None:
    model = HustModel(params)
    model.reset(0.0, 2e5, 3e5)  # pushed into the cap-end stop by 3e5 * A2 > 2e5 * A1
    start = model.state
    for _ in range(500):
        model.step(np.array([NULL, NULL]), params.period)
    assert_array_equal(model.state, start)
    balanced = HustModel(params)  # mid-stroke with p1 A1 = p2 A2: no force, no motion
    balanced.reset(0.1, 4.12e5, 4.9e5)
    for _ in range(500):
        balanced.step(np.array([NULL, NULL]), params.period)
    assert_allclose(balanced.state, [0.1, 0.0, 4.12e5, 4.9e5, 0.0], rtol=0, atol=1e-9)


def test_blocked_chamber_charges_to_ps_and_exhausts_to_patm_without_overshoot(params: HustParams) -> None:
    model = HustModel(params)
    model.reset(0.3, PS, PATM)  # chamber 1 at ps holds the piston at x = L: chamber 2 is V20 only
    charging = simulate(model, lambda t: np.array([5.0, 5.0]), 0.07)[0][:, 3]
    assert np.all(np.diff(charging) >= 0.0) and charging.max() <= PS
    assert_allclose(charging[-1], PS, rtol=1e-9)
    exhausting = simulate(model, lambda t: np.array([5.0, 0.0]), 0.07)[0][:, 3]
    assert np.all(np.diff(exhausting) <= 0.0) and exhausting.min() >= PATM
    assert_allclose(exhausting[-1], PATM, rtol=1e-9)
    assert model.state[0] == 0.3


@pytest.mark.parametrize(("u", "stop"), [((5.0, 0.0), 0.3), ((0.0, 5.0), 0.0)])
def test_driving_hard_into_an_end_stop(params: HustParams, u: tuple[float, float], stop: float) -> None:
    model = HustModel(params)
    model.reset(0.15)
    states, _ = simulate(model, lambda t: np.array(u), 1.0)
    assert np.all(np.isfinite(states))
    assert states[:, 0].min() >= 0.0 and states[:, 0].max() <= 0.3
    assert np.abs(states[:, 1]).max() > 0.3  # it hit the stop at speed
    assert_allclose(states[-1, :2], [stop, 0.0], rtol=0, atol=0)
    assert states[:, 2:4].min() > 0.9 * PATM and states[:, 2:4].max() < 1.1 * PS
    lg = params.lugre
    assert np.abs(states[:, 4]).max() <= max(lg.positive.static_force, lg.negative.static_force) / lg.sigma0
    assert_allclose(sorted(states[-1, 2:4]), [PATM, PS], rtol=1e-6)


@pytest.mark.parametrize("exponent", [1.0, 1.3997])
def test_chamber_mass_and_energy_balance(params: HustParams, exponent: float) -> None:
    """E_i - n R T Q_i + (n - 1) W_i is conserved; for n = 1, p V / (R T) changes by the valve mass."""
    model = HustModel(with_method(params, {"pneumatics.chamber_exponent": exponent}))
    model.reset(0.15, 2.5e5, 2.5e5 * 4.9e-4 / 4.12e-4)
    start = model.state
    simulate(model, mixed_run, 1.0)
    end, rt = model.state, 287.0 * 295.0
    areas, dead = np.array([4.9e-4, 4.12e-4]), np.array([9.8e-7, 8.24e-7])
    volumes = lambda s: dead + areas * np.array([s[0], 0.3 - s[0]])  # noqa: E731
    energy_change = end[2:4] * volumes(end) - start[2:4] * volumes(start)
    balance = exponent * rt * model.valve_mass - (exponent - 1.0) * model.boundary_work
    assert np.abs(model.valve_mass).min() > 1e-5  # real flow went through both valves
    assert_allclose(energy_change, balance, rtol=1e-11)
    if exponent == 1.0:
        assert_allclose(energy_change / rt, model.valve_mass, rtol=1e-11)


def test_friction_truth_follows_lugre_at_constant_sliding(params: HustParams) -> None:
    model = HustModel(params)
    model.reset(0.02, PATM, PATM)
    for _ in range(200):
        model.step(np.array([3.2, 1.8]), params.period)
        truth = model.truth()
    assert truth["velocity"] > 0.1
    lg = params.lugre.as_array()
    assert_allclose(truth["friction"], lugre.steady_state_force(truth["velocity"], lg), rtol=2e-3)


def test_steps_are_deterministic_and_reset_restarts(params: HustParams) -> None:
    a, b = HustModel(params), HustModel(params)
    runs = []
    for model in (a, b, a):
        model.reset(0.15, 2.5e5, 2.9e5)
        runs.append(simulate(model, mixed_run, 0.5)[0])
    assert_array_equal(runs[0], runs[1])
    assert_array_equal(runs[0], runs[2])
    assert a.t == pytest.approx(0.5, abs=params.period)


def test_commands_are_clamped_and_checked(params: HustParams) -> None:
    model = HustModel(params)
    assert_array_equal(model.step(np.array([7.0, -1.0]), params.period), [5.0, 0.0])
    with pytest.raises(CommandError):
        model.step(np.array([np.nan, 2.5]), params.period)
    with pytest.raises(CommandError):
        model.step(np.array([2.5, 2.5, 2.5]), params.period)
    with pytest.raises(CommandError):
        model.step(np.array([2.5, 2.5]), -1.0)


def test_valve_dead_time_and_lag(params: HustParams) -> None:
    lagged = with_method(params, {"valves.lag_time_constant": 0.01, "valves.dead_time": 0.005})
    model = HustModel(lagged)
    h, t_sub = params.period, params.period / 16
    seen = []
    for _ in range(round(0.03 / h)):
        model.step(np.array([5.0, 0.0]), h)
        seen.append((model.t, model.valve_voltages[0]))
    for t, u1 in seen:
        expected = NULL + 2.5 * (1.0 - math.exp(-max(t - 0.005, 0.0) / 0.01))
        assert_allclose(u1, expected, atol=2.5 * t_sub / 0.01)  # dead time resolved to one sub-step
    assert seen[2][1] == NULL  # still closed 3.5 ms after the command


def test_valve_dead_time_replays_the_command_history(params: HustParams) -> None:
    """With only a dead time, the valves see at time t the command applied at or before t - Td."""
    model = HustModel(with_method(params, {"valves.dead_time": 0.005}))
    h, last_sub = params.period, params.period * 15 / 16  # valve_voltages: the last sub-step's input
    for k in range(60):
        model.step(np.array([NULL + 0.01 * k, NULL - 0.01 * k]), h)
        j = math.floor((k * h + last_sub - 0.005) / h + 1e-9)
        expected = NULL + 0.01 * j if j >= 0 else NULL
        assert_allclose(model.valve_voltages, [expected, 2 * NULL - expected], rtol=0, atol=1e-12)


def test_divergence_raises_a_named_error() -> None:
    """A far too long sub-step on a tiny chamber makes RK4 unstable: the model says so."""
    model = HustModel(load_hust_params(overrides={"integrator.method": "rk4", "integrator.max_substep": 0.01,
                                                 "cylinder.dead_volume_rod": 1e-10}))
    model.reset(0.3, PS, PATM)
    with pytest.raises(PlantDivergedError, match="diverged"):
        for _ in range(100):
            model.step(np.array([5.0, 5.0]), 0.01)
    assert np.all(np.isfinite(model.state))  # the last good state is kept


def _write(tmp_path: Path, edit: Callable[[dict], None]) -> Path:
    document = read_yaml(default_config())
    edit(document["hust_plant"]["ros__parameters"])
    path = tmp_path / "hust.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize(("edit", "name"), [
    (lambda p: p["cylinder"].pop("mass"), "cylinder.mass"),
    (lambda p: p["lugre"]["positive"].update(viscous="a lot"), "lugre.positive.viscous"),
    (lambda p: p.update(period=-0.001), "period"),
    (lambda p: p["cylinder"].update(mass=-0.5), "cylinder.mass"),
    (lambda p: p["sensors"]["pressure"].update(adc_bits=12.5), "sensors.pressure.adc_bits"),
    (lambda p: p["valves"].update(laminar_ratio=0.3), "laminar_ratio"),
    (lambda p: p["integrator"].update(method="rk5"), "integrator.method"),
    (lambda p: p["integrator"].update(rtol=0.0), "integrator.rtol"),
    (lambda p: p["integrator"].update(stiff_fraction=1.5), "integrator.stiff_fraction"),
])
def test_bad_parameters_are_named(tmp_path: Path, edit: Callable[[dict], None], name: str) -> None:
    with pytest.raises(ParameterError, match=name.replace(".", r"\.")):
        load_hust_params(_write(tmp_path, edit))


def test_defaults_are_the_papers(params: HustParams) -> None:
    assert params.period == 0.00116
    assert params.pneumatics.supply_pressure == PS and params.pneumatics.atmospheric_pressure == PATM
    assert params.valves.lag_time_constant == 0.0 and params.valves.dead_time == 0.0
    assert not params.sensors.noise and not params.sensors.calibration_error
    overridden = load_hust_params(overrides={"pneumatics.supply_pressure": 6e5})
    assert overridden.pneumatics.supply_pressure == 6e5


def test_an_unknown_method_is_named_with_the_choices(tmp_path: Path) -> None:
    path = _write(tmp_path, lambda p: p["integrator"].update(method="rk5"))
    with pytest.raises(ParameterError, match=r"integrator\.method.*'rk4', 'dopri5', 'bs3'.*'rk5'"):
        load_hust_params(path)


def test_the_method_option_selects_the_integrator(tmp_path: Path) -> None:
    """Each method gives its own trajectory (not RK4's bit for bit), and the YAML key selects it."""
    assert load_hust_params().integrator.method == "rk4"  # the default keeps the pinned figures
    path = _write(tmp_path, lambda p: p["integrator"].update(method="bs3"))
    assert load_hust_params(path).integrator.method == "bs3"
    finals = {}
    for method in METHODS:
        model = HustModel(load_hust_params(overrides={"integrator.method": method}))
        model.reset(0.15, 2.5e5, 2.5e5 * 4.9e-4 / 4.12e-4)
        finals[method] = simulate(model, mixed_run, 0.3)[0][-1]
    assert len({tuple(f) for f in finals.values()}) == len(METHODS)
    for method in METHODS:
        assert_allclose(finals[method][0], finals["rk4"][0], rtol=0, atol=1e-6)
    by_yaml = HustModel(load_hust_params(path))
    by_yaml.reset(0.15, 2.5e5, 2.5e5 * 4.9e-4 / 4.12e-4)
    assert_array_equal(simulate(by_yaml, mixed_run, 0.3)[0][-1], finals["bs3"])


@pytest.mark.parametrize(("method", "root", "value"), [("bs3", 1.5961, 0.0), ("dopri5", 3.3066, 1.0)])
def test_the_step_cap_keeps_stiff_modes_damped_without_sign_flips(method: str, root: float, value: float) -> None:
    """bs3's R(-z) reaches 0 at 1.596 (1 - z + z^2/2 - z^3/6); dopri5's returns to 1 at its stability limit."""
    a, b, _, _ = PAIRS[method]()
    z0 = damping_interval(a, b)
    assert z0 == pytest.approx(root, abs=1e-4)
    assert stability_function(a, b, -z0) == pytest.approx(value, abs=1e-9)
    inside = [stability_function(a, b, -z) for z in np.linspace(1e-3, z0 * 0.999, 200)]
    assert min(inside) > 0.0 and max(inside) < 1.0


def test_a_copied_or_pickled_model_steps_on_its_own_state(params: HustParams) -> None:
    """The state lives in one array whose parts are views: a deep copy or a pickle must own its views."""
    model = HustModel(params)
    model.reset(0.15, 2.5e5, 2.9e5)
    simulate(model, mixed_run, 0.1)
    start = model.state
    copies = [copy.deepcopy(model), pickle.loads(pickle.dumps(model))]
    ends = [simulate(m, mixed_run, 0.1)[0][-1] for m in copies]
    assert_array_equal(model.state, start)  # stepping the copies left the original alone
    assert not np.array_equal(ends[0], start)  # and the copies moved
    assert_array_equal(ends[0], ends[1])
    assert_array_equal(simulate(model, mixed_run, 0.1)[0][-1], ends[0])


def test_set_state_puts_the_plant_in_a_state_and_steps_on_from_it_as_from_that_state_reached() -> None:
    params = load_hust_params()
    reached = HustModel(params)
    reached.reset(0.1, 3.0e5, 2.0e5)
    for _ in range(200):
        reached.step(np.array([3.5, 1.5]), params.period)
    placed = HustModel(params)
    placed.set_state(reached.state)
    np.testing.assert_allclose(placed.state, reached.state, rtol=1e-15)
    for model in (reached, placed):
        for _ in range(50):
            model.step(np.array([1.0, 4.0]), params.period)
    np.testing.assert_allclose(placed.state, reached.state, rtol=1e-9, atol=1e-12)
    for bad in ([0.1, 0.0, 3e5, 2e5], [0.4, 0.0, 3e5, 2e5, 0.0], [0.1, 0.0, -1.0, 2e5, 0.0],
                [0.1, np.nan, 3e5, 2e5, 0.0]):
        with pytest.raises(ValueError, match="state"):
            placed.set_state(np.array(bad))
