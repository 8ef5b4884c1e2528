"""The sandia plant: modal frequencies, energy, convergence in the mode count, reference solution, bad input."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError
from plant_nodes.models.sandia import SandiaModel, SandiaParams, load_sandia_params
from plant_nodes.models.sandia_modes import clamped_free_roots, clamped_free_tip_mass_roots

CLAMPED_FREE_HZ = (0.871, 5.458, 15.28)  # uniform cantilever, beta L = 1.8751, 4.6941, 7.8548 (docs/sandia.md)
FREE_HUB_HZ = (2.17, 5.94, 15.45)  # exact hub-beam frequency equation, J_hub = 0.06: 2.1731, 5.9352, 15.4469 Hz
CLAMPED = {"hub.inertia": 1.0e9, "motor.open_circuit": True}
CONSERVATIVE = {"motor.open_circuit": True, "beam.damping_ratio": 0.0, "hub.viscous_friction": 0.0}


def linear_frequencies_hz(model: SandiaModel, spin: float = 0.0) -> np.ndarray:
    """Natural frequencies [Hz] of the model's own right-hand side linearised about q = 0 at hub rate ``spin``."""
    y0 = np.zeros(model.size)
    y0[model.n_modes + 1] = spin
    base = model.derivatives(y0, 0.0)
    jac = np.empty((model.size, model.size))
    for j in range(model.size):
        e = np.zeros(model.size)
        e[j] = 1e-7
        jac[:, j] = (model.derivatives(y0 + e, 0.0) - base) / 1e-7
    lam = np.linalg.eigvals(jac)
    return np.sort(np.abs(lam.imag[lam.imag > 1e-3])) / (2 * math.pi)


def run(model: SandiaModel, volts: object, duration: float) -> None:
    h = model.params.period
    for k in range(round(duration / h)):
        model.step(np.array([volts(k * h)]), h)  # type: ignore[operator]


def slew_volts(t: float) -> float:
    """A rough open-loop slew: +6 V, -6 V, then 0 V (back-EMF braking)."""
    return 6.0 if t < 0.6 else -6.0 if t < 1.1 else 0.0


@pytest.fixture(scope="module")
def params() -> SandiaParams:
    return load_sandia_params()


def test_clamped_hub_frequencies_equal_clamped_free_beam(params: SandiaParams) -> None:
    model = SandiaModel(load_sandia_params(overrides=CLAMPED))
    assert_allclose(linear_frequencies_hz(model), CLAMPED_FREE_HZ, rtol=5e-3)
    assert_allclose(clamped_free_roots(3), (1.8751, 4.6941, 7.8548), atol=1e-4)


def test_free_hub_frequencies(params: SandiaParams) -> None:
    model = SandiaModel(load_sandia_params(overrides={"motor.open_circuit": True}))
    freqs = linear_frequencies_hz(model)
    assert_allclose(freqs, FREE_HUB_HZ, rtol=5e-3)


@pytest.mark.parametrize("modes", [1, 2, 4, 8])
def test_tip_mass_frequencies_converge_to_the_exact_beam(modes: int) -> None:
    """With a 0.1 kg tip mass the shapes are no longer exact modes: Rayleigh-Ritz converges from above."""
    p = load_sandia_params(overrides={**CLAMPED, "tip.mass": 0.1, "beam.modes": modes})
    mu = 0.1 / (p.beam.mass_per_length * p.beam.length)
    roots = clamped_free_tip_mass_roots(1, mu)
    exact = roots[0] ** 2 * math.sqrt(p.beam.bending_stiffness / p.beam.mass_per_length) / p.beam.length**2
    first = linear_frequencies_hz(SandiaModel(p))[0]
    error = first / (exact / (2 * math.pi)) - 1.0
    assert error >= -1e-9  # upper bound property of assumed modes
    assert error < {1: 2e-2, 2: 1e-3, 4: 1e-4, 8: 2e-5}[modes]


def test_centrifugal_stiffening_southwell_coefficient() -> None:
    """In-plane (lead-lag) bending of a spinning cantilever: omega^2 = omega0^2 + (S - 1) Omega^2.

    For small Omega, S is the first-order perturbation int (L^2 - x^2)/2 phi1'^2 / int phi1^2 = 1.1933
    (the Southwell coefficient of the uniform cantilever with no hub radius, Wright et al. 1982);
    the -1 is the in-plane rotation of the deflection.
    """
    model = SandiaModel(load_sandia_params(overrides={**CLAMPED, "beam.modes": 6}))
    omega0 = 2 * math.pi * linear_frequencies_hz(model)[0]
    spin = 0.3
    omega = 2 * math.pi * linear_frequencies_hz(model, spin)[0]
    southwell = (omega**2 - omega0**2) / spin**2 + 1.0
    assert southwell == pytest.approx(1.1933, rel=2e-3)


@pytest.mark.parametrize("plane", ["horizontal", "vertical"])
def test_energy_is_conserved_with_motor_open_and_no_damping(plane: str) -> None:
    model = SandiaModel(load_sandia_params(overrides={**CONSERVATIVE, "plane": plane}))
    n = model.n_modes
    y0 = np.zeros(model.size)
    y0[0], y0[1], y0[2], y0[n + 1], y0[n + 2] = 0.3, 0.05, -0.004, 4.0, 0.2
    model.reset(state=y0)
    e0 = model.energy()
    energies = []
    for _ in range(4):
        run(model, lambda t: 0.0, 1.0)
        energies.append(model.energy())
    assert np.max(np.abs(np.array(energies) / e0 - 1.0)) < 1e-8
    # the tight reference conserves it to its tolerance too: the invariant belongs to the equations
    sol = solve_ivp(lambda t, y: model.derivatives(y, 0.0), (0.0, 2.0), y0, method="DOP853", rtol=1e-11,
                    atol=1e-13)
    assert model.energy(sol.y[:, -1]) / e0 - 1.0 == pytest.approx(0.0, abs=1e-9)


def test_damping_and_back_emf_dissipate_energy() -> None:
    model = SandiaModel(load_sandia_params())
    y0 = np.zeros(model.size)
    y0[1], y0[model.n_modes + 1] = 0.05, 2.0
    model.reset(state=y0)
    last = model.energy()
    for _ in range(10):
        run(model, lambda t: 0.0, 0.2)
        assert model.energy() < last
        last = model.energy()


def test_clamped_beam_decays_at_the_modal_damping_ratio() -> None:
    model = SandiaModel(load_sandia_params(overrides={**CLAMPED, "beam.damping_ratio": 0.02}))
    y0 = np.zeros(model.size)
    y0[1] = 0.01  # mode 1 only: the modes are uncoupled with the hub clamped
    model.reset(state=y0)
    w = []
    for _ in range(4000):
        model.step(np.array([0.0]), 1e-3)
        w.append(model.state[1])
    peaks = [w[i] for i in range(1, len(w) - 1) if w[i - 1] < w[i] > w[i + 1]]
    decrement = math.log(peaks[0] / peaks[2]) / 2
    assert decrement / (2 * math.pi) == pytest.approx(0.02, rel=2e-2)


@pytest.mark.parametrize("plane", ["horizontal", "vertical"])
def test_fixed_step_matches_a_tight_reference_solution(plane: str) -> None:
    model = SandiaModel(load_sandia_params(overrides={"plane": plane}))
    run(model, slew_volts, 2.0)
    h = model.params.period
    y, t = np.zeros(model.size), 0.0
    for k in range(round(2.0 / h)):  # the voltage is piecewise constant per period: integrate period by period
        volts = slew_volts(k * h)
        sol = solve_ivp(lambda _t, s, v=volts: model.derivatives(s, v), (t, t + h), y, method="DOP853",
                        rtol=1e-11, atol=1e-13)
        y, t = sol.y[:, -1], t + h
    assert_allclose(model.state[:-1], y, rtol=1e-6, atol=5e-8)


def test_more_modes_converge() -> None:
    """Tip deflection of the same open-loop slew with 1, 2, 3, 5 modes against 8: the error shrinks."""
    def tip_history(modes: int) -> np.ndarray:
        model = SandiaModel(load_sandia_params(overrides={"beam.modes": modes}))
        out = []
        for k in range(1500):
            model.step(np.array([slew_volts(k * 1e-3)]), 1e-3)
            out.append(model.truth()["tip_deflection"])
        return np.array(out)

    reference = tip_history(8)
    errors = [np.max(np.abs(tip_history(n) - reference)) for n in (1, 2, 3, 5)]
    assert all(b < a for a, b in itertools.pairwise(errors))
    assert errors[2] < 0.02 * np.max(np.abs(reference))


def test_voltage_is_clamped_and_counted(params: SandiaParams) -> None:
    model = SandiaModel(params)
    assert model.step(np.array([25.0]), 1e-3)[0] == 10.0
    assert model.step(np.array([-10.5]), 1e-3)[0] == -10.0
    assert model.step(np.array([3.0]), 1e-3)[0] == 3.0
    assert model.clamped_steps == 2
    assert model.state[-1] == 3.0
    with pytest.raises(CommandError, match="finite"):
        model.step(np.array([math.nan]), 1e-3)
    with pytest.raises(CommandError, match="step h"):
        model.step(np.array([0.0]), 0.0)


def test_open_circuit_gives_no_torque() -> None:
    model = SandiaModel(load_sandia_params(overrides={"motor.open_circuit": True}))
    model.step(np.array([10.0]), 1e-3)
    assert model.truth()["hub_angle"] == 0.0


@pytest.mark.parametrize(("key", "value", "name"), [
    ("beam.youngs_modulus", 0.0, "beam.youngs_modulus"),
    ("beam.density", -2700.0, "beam.density"),
    ("beam.thickness", 0.0, "beam.thickness"),
    ("beam.modes", 0, "beam.modes"),
    ("hub.inertia", 0.0, "hub.inertia"),
    ("tip.mass", -0.1, "tip.mass"),
    ("plane", "diagonal", "plane"),
])
def test_bad_parameters_are_named(key: str, value: object, name: str) -> None:
    with pytest.raises(ParameterError, match=name.replace(".", r"\.")):
        load_sandia_params(overrides={key: value})


def test_amplifier_range_must_contain_zero() -> None:
    with pytest.raises(ParameterError, match="amplifier"):
        load_sandia_params(overrides={"amplifier.voltage_min": 1.0})


def test_truth_has_modes_and_tip(params: SandiaParams) -> None:
    model = SandiaModel(params)
    run(model, slew_volts, 0.5)
    truth = model.truth()
    q = np.array([truth[f"q{i}"] for i in (1, 2, 3)])
    assert truth["tip_deflection"] == pytest.approx(float(model.matrices.tip_shape @ q), rel=1e-12)
    assert truth["voltage"] == 6.0
    assert math.isfinite(model.energy()) and model.energy() > 0.0


def test_set_state_continues_a_trajectory_exactly(params: SandiaParams) -> None:
    """A window re-initialised at a recorded state (identification) goes on as the uninterrupted run did."""
    a, b = SandiaModel(params), SandiaModel(params)
    h = params.period
    for k in range(300):
        a.step(np.array([slew_volts(k * h)]), h)
    middle = a.state
    assert np.all(middle[1:a.size] != 0.0)  # the beam bends and rings: set_state must carry every mode
    for k in range(300, 500):
        a.step(np.array([slew_volts(k * h)]), h)
    for _ in range(50):
        b.step(np.array([0.0]), h)
    b.set_state(middle[:b.size])
    assert_allclose(b.state[:b.size], middle[:b.size], rtol=0, atol=0)
    assert b.t == pytest.approx(50 * h)  # time goes on from where it was: no reset
    for k in range(300, 500):
        b.step(np.array([slew_volts(k * h)]), h)
    assert_allclose(b.state, a.state, rtol=0, atol=1e-15)


def test_set_state_refuses_a_bad_state(params: SandiaParams) -> None:
    model = SandiaModel(params)
    with pytest.raises(ValueError, match=f"{model.size} finite values"):
        model.set_state(np.zeros(model.size - 1))
    with pytest.raises(ValueError, match=f"{model.size} finite values"):
        model.set_state(np.full(model.size, math.nan))
