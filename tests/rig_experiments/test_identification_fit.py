"""rig_experiments.identification.fit on a problem small enough to know its answer (a decay a exp(-b t)), and the
fit's options given beside the config."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml
from scipy import sparse

from msgs_bridge.errors import ParameterError
from rig_experiments.identification import fit as fitting
from rig_experiments.identification.config import Estimate, IdentificationParams, load_identification_params
from rig_experiments.identification.identify import with_command_delay
from rig_experiments.identification.validation import NOISE_SEED_OFFSET, sensor_seeds
from tests.rig_experiments.identification_support import CONFIG

TRUE = {"a": 2.0, "b": 3.0}
START = {"a": 0.5, "b": 0.4}
T = np.linspace(0.0, 2.0, 200)
SIGMA = 0.01


def decay_problem() -> fitting.Problem:
    measured = TRUE["a"] * np.exp(-TRUE["b"] * T) + SIGMA * np.random.default_rng(1).standard_normal(T.size)

    def residuals(values: dict[str, float], _nuisance: np.ndarray) -> np.ndarray:
        return (values["a"] * np.exp(-values["b"] * T) - measured) / SIGMA

    none = np.empty(0)
    return fitting.Problem(residuals, np.zeros(T.size, dtype=int), none, none, none,
                           sparse.csr_matrix((T.size, 0)), scale_floor=0.0)


def decay_params(max_nfev: int, continuations: int) -> IdentificationParams:
    params = load_identification_params("hust")
    return replace(params, estimate=Estimate(names=("a", "b"), low=(0.01, 0.01), high=(100.0, 100.0)),
                   least_squares=replace(params.least_squares, max_nfev=max_nfev, continuations=continuations),
                   autocorrelation_lag=0)


def run_fit(max_nfev: int, continuations: int) -> fitting.FitResult:
    result, _nuisance = fitting.fit(decay_problem(), START, {}, decay_params(max_nfev, continuations), ("y",))
    return result


def test_a_fit_with_room_converges_in_one_run_onto_the_truth() -> None:
    result = run_fit(max_nfev=200, continuations=3)
    assert result.runs == 1 and "termination condition" in result.status
    for e in result.estimates:
        assert e.low <= TRUE[e.name] <= e.high, e


def test_a_run_that_ends_at_its_limit_is_continued_to_the_same_optimum() -> None:
    converged = run_fit(max_nfev=200, continuations=0)
    cut = run_fit(max_nfev=3, continuations=0)
    assert cut.runs == 1 and "maximum number of function evaluations" in cut.status
    assert cut.cost > converged.cost * 1.01  # three evaluations are not enough here
    continued = run_fit(max_nfev=3, continuations=20)
    assert continued.runs > 1 and "termination condition" in continued.status
    assert continued.nfev > cut.nfev  # the evaluations of every run are counted
    for name in TRUE:
        assert continued.values[name] == pytest.approx(converged.values[name], rel=1e-5)


def test_continuations_stop_at_their_number() -> None:
    result = run_fit(max_nfev=1, continuations=2)
    assert result.runs == 3 and result.nfev == 3
    assert "maximum number of function evaluations" in result.status


def line_problem(seed: int) -> fitting.Problem:
    """y = a t + b: a cost exactly quadratic in the physical a and b, whatever the fit's log-parameters."""
    measured = TRUE["a"] * T + TRUE["b"] + SIGMA * np.random.default_rng(seed).standard_normal(T.size)

    def residuals(values: dict[str, float], _nuisance: np.ndarray) -> np.ndarray:
        return (values["a"] * T + values["b"] - measured) / SIGMA

    none = np.empty(0)
    return fitting.Problem(residuals, np.zeros(T.size, dtype=int), none, none, none, sparse.csr_matrix((T.size, 0)))


def test_a_quadratic_cost_profiles_to_the_linearised_interval() -> None:
    result, _ = fitting.fit(line_problem(2), START, {}, decay_params(200, 0), ("y",), profile=("a", "b"))
    for e in result.estimates:
        assert e.profile is not None and not (e.profile.open_low or e.profile.open_high)
        # the crossing is found to 2 % of the quantile in sqrt(rise), so to about 2 % of the half-width
        assert e.profile.low == pytest.approx(e.low, abs=0.03 * e.half_width), e
        assert e.profile.high == pytest.approx(e.high, abs=0.03 * e.half_width), e
        assert e.profile.refits <= 2 * fitting.PROFILE_STEPS + 1


def test_profile_intervals_of_a_curved_cost_cover_the_truth_at_their_confidence() -> None:
    """A decay in noise of 1.5 (its start is 2): the cost is far from quadratic in b, the linearised 95 %
    intervals hold the truth in 80 % of 200 draws, the profile's in 93.5 % (the rest is the residual scale
    estimated from 80 samples)."""
    t = np.linspace(0.0, 4.0, 80)
    sigma, draws = 1.5, 200
    profiled = linearised = 0
    for seed in range(draws):
        measured = TRUE["a"] * np.exp(-TRUE["b"] * t) + sigma * np.random.default_rng(seed).standard_normal(t.size)

        def residuals(values: dict[str, float], _nuisance: np.ndarray, y: np.ndarray = measured) -> np.ndarray:
            return (values["a"] * np.exp(-values["b"] * t) - y) / sigma

        none = np.empty(0)
        problem = fitting.Problem(residuals, np.zeros(t.size, dtype=int), none, none, none,
                                  sparse.csr_matrix((t.size, 0)))
        result, _ = fitting.fit(problem, START, {}, decay_params(200, 0), ("y",), profile=("b",))
        b = next(e for e in result.estimates if e.name == "b")
        assert b.profile is not None
        profiled += b.profile.low <= TRUE["b"] <= b.profile.high
        linearised += b.low <= TRUE["b"] <= b.high
    assert 0.90 * draws <= profiled <= 0.98 * draws, profiled
    assert linearised < 0.85 * draws, linearised


def test_a_profile_of_a_parameter_not_fitted_is_refused() -> None:
    with pytest.raises(ParameterError, match="profile: 'c' is not a fitted parameter"):
        fitting.fit(decay_problem(), START, {}, decay_params(200, 0), ("y",), profile=("c",))


def test_a_command_delay_given_replaces_the_configs() -> None:
    params = load_identification_params("hust")
    assert with_command_delay(params, None) is params
    assert with_command_delay(params, 1).command_delay_samples == 1
    for bad in (-1, True, 1.5):
        with pytest.raises(ParameterError, match="command delay: expected a whole number of samples"):
            with_command_delay(params, bad)  # type: ignore[arg-type]


OFFSET = -0.3  # a signed term of the decay, a sensor's offset: fitted from 0 (fit.Additive)
OFFSET_TERM = fitting.Additive(unit=0.1, bound=10.0, resolution=0.05, unit_name="1")


def offset_decay_problem(offset: float) -> fitting.Problem:
    measured = TRUE["a"] * np.exp(-TRUE["b"] * T) + offset + SIGMA * np.random.default_rng(2).standard_normal(T.size)

    def residuals(values: dict[str, float], _nuisance: np.ndarray) -> np.ndarray:
        return (values["a"] * np.exp(-values["b"] * T) + values["c"] - measured) / SIGMA

    none = np.empty(0)
    return fitting.Problem(residuals, np.zeros(T.size, dtype=int), none, none, none, sparse.csr_matrix((T.size, 0)))


@pytest.mark.parametrize("offset", [OFFSET, 0.0])
def test_a_signed_term_is_fitted_from_zero_with_its_interval(offset: float) -> None:
    result, _ = fitting.fit(offset_decay_problem(offset), START, {}, decay_params(200, 0), ("y",),
                            additive={"c": OFFSET_TERM})
    by_name = {e.name: e for e in result.estimates}
    assert [e.name for e in result.estimates] == ["a", "b", "c"]
    c = by_name["c"]
    assert c.signed and not by_name["a"].signed and c.start == 0.0 and c.unit == "1"
    for e in result.estimates:
        assert e.low <= {**TRUE, "c": offset}[e.name] <= e.high, e
    assert c.half_width < OFFSET_TERM.resolution  # a term known this well is identifiable, even at 0
    assert c.identifiable


def test_the_parameterisation_of_a_signed_term_is_linear_and_its_jacobian_exact() -> None:
    shape = fitting.Parameterisation(START, decay_params(10, 0), (), {"c": OFFSET_TERM})
    z = np.array([0.3, -0.2, -4.0])
    values = shape.values(z)
    assert values["c"] == pytest.approx(-0.4) and values["a"] == pytest.approx(START["a"] * np.exp(0.3))
    assert shape.lower[2] == -OFFSET_TERM.bound and shape.upper[2] == OFFSET_TERM.bound
    step = 1e-7
    numeric = np.column_stack([(np.array(list(shape.values(z + step * np.eye(3)[k]).values()))
                                - np.array(list(values.values()))) / step for k in range(3)])
    assert np.allclose(shape.jacobian(z), numeric, rtol=1e-5, atol=1e-9)


def test_an_interval_wider_than_the_resolution_and_the_value_is_not_identifiable() -> None:
    term = fitting.Estimate("calibration.p1.offset", 0.0, 300.0, 2500.0, "Pa", False, resolution=2000.0, signed=True)
    assert not term.identifiable
    assert replace(term, half_width=1500.0).identifiable  # within the resolution, though above the value
    assert replace(term, value=3000.0).identifiable  # above the resolution, within the value


@pytest.mark.parametrize(("calibration", "expected"), [
    ({"terms": ["zero"]}, "calibration.terms: expected one or both of ['offset', 'gain'], once each, got ['zero']"),
    ({"terms": []}, "calibration.terms: expected one or both of"),
    ({"channels": ["p1", "p1"]}, "calibration.channels lists a channel twice"),
])
def test_a_malformed_calibration_section_is_refused(tmp_path, calibration: dict, expected: str) -> None:
    document = yaml.safe_load(CONFIG.read_text())
    document["hust_identification"]["ros__parameters"]["calibration"].update(calibration)
    path = tmp_path / "identification.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ParameterError, match=expected.replace("[", r"\[").replace("]", r"\]")):
        load_identification_params("hust", path)


def test_both_runs_of_a_rig_draw_keep_its_sensors_and_a_mismatch_draws_other_run_has_other_noise() -> None:
    """The rig scenario's calibration errors belong to the rig: the validation's other run must read through the
    same sensors (the emulator seeds a sensor set's calibration and noise together)."""
    assert sensor_seeds("hust", 5, "rig") == ({"sensors.seed": 5}, {"sensors.seed": 5})
    assert sensor_seeds("hust", 5, "mismatch") == ({}, {"sensors.seed": 5 + NOISE_SEED_OFFSET})
