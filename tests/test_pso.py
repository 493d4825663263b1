"""Tests of the particle swarm optimiser (thesis Eqs 5-32..5-34)."""

from __future__ import annotations

import numpy as np
import pytest

from mreseat_control.pso import PsoOptions, inertia_weight, minimize
from mreseat_core.errors import ParameterError


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum((x - 0.3) ** 2, axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def test_sphere_minimum() -> None:
    # Known minimum: x* = 0.3 in every dimension, f* = 0.
    res = minimize(sphere, [-5.0] * 3, [5.0] * 3, np.random.default_rng(1),
                   PsoOptions(n_iterations=100))
    np.testing.assert_allclose(res.best_position, 0.3, atol=1e-3)
    assert res.best_fitness < 1e-6
    assert np.all(np.diff(res.history) <= 0)  # global best never gets worse
    assert res.n_evaluations == 50 * 101


def test_rosenbrock_minimum() -> None:
    # Known minimum: (1, 1), f* = 0.
    res = minimize(rosenbrock, [-2.0, -2.0], [2.0, 2.0], np.random.default_rng(3),
                   PsoOptions(n_iterations=200))
    np.testing.assert_allclose(res.best_position, [1.0, 1.0], atol=2e-2)
    assert res.best_fitness < 1e-3


def test_reproducible_with_seed_and_vectorised_calls() -> None:
    calls: list[tuple[int, ...]] = []

    def f(x: np.ndarray) -> np.ndarray:
        calls.append(x.shape)
        return sphere(x)

    a = minimize(f, [-1.0] * 2, [1.0] * 2, np.random.default_rng(42), PsoOptions(n_iterations=5))
    b = minimize(sphere, [-1.0] * 2, [1.0] * 2, np.random.default_rng(42),
                 PsoOptions(n_iterations=5))
    np.testing.assert_array_equal(a.best_position, b.best_position)
    assert calls == [(50, 2)] * 6  # one call per generation, whole swarm at once


def test_positions_stay_in_box_and_nan_is_worst() -> None:
    seen = []

    def f(x: np.ndarray) -> np.ndarray:
        seen.append(x.copy())
        out = np.sum(x, axis=1)  # minimum at the lower corner
        out[0] = np.nan
        return out

    res = minimize(f, [0.0, 1.0], [1.0, 3.0], np.random.default_rng(0), PsoOptions(n_iterations=20))
    allx = np.concatenate(seen)
    assert np.all(allx.min(axis=0) >= [0.0, 1.0])
    assert np.all(allx.max(axis=0) <= [1.0, 3.0])
    np.testing.assert_allclose(res.best_position, [0.0, 1.0], atol=1e-6)


def test_inertia_decreases_linearly_eq_5_34() -> None:
    # Eq. 5-34 with w_max = 0.9, w_min = 0.4, iter_max = 10.
    assert inertia_weight(0, 10, 0.9, 0.4) == pytest.approx(0.9)
    assert inertia_weight(5, 10, 0.9, 0.4) == pytest.approx(0.65)
    assert inertia_weight(10, 10, 0.9, 0.4) == pytest.approx(0.4)


def test_bad_options_rejected() -> None:
    with pytest.raises(ParameterError, match="n_particles=1 is out of range"):
        PsoOptions(n_particles=1)
    with pytest.raises(ParameterError, match="upper > lower"):
        minimize(sphere, [1.0], [0.0], np.random.default_rng(0))
