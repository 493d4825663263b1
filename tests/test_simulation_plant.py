"""The discretised plant against scipy.signal on the same state space and against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from mreseat_control.passive import PassiveController
from mreseat_core.errors import ParameterError, SimulationError
from mreseat_plant.excitation import harmonic, make_excitation
from mreseat_plant.models.seat import mre_seat_model
from mreseat_plant.simulation import (
    DiscretePlant,
    FixedMre,
    SimulationConfig,
    constant_current_states,
    default_plant_for,
    simulate,
)

K_MRE, C_MRE = 12000.0, 80.0  # plain numbers in the range of Eqs 4-20/4-21 at 0-2 A


def _fixed_plant(discretisation: str = "foh") -> DiscretePlant:
    return DiscretePlant(mre_seat_model(0.0, 0.0), FixedMre(K_MRE, C_MRE), dt_s=1e-3,
                         discretisation=discretisation)


def _reference_ss() -> scipy.signal.StateSpace:
    ss = mre_seat_model(K_MRE, C_MRE).state_space()
    return scipy.signal.StateSpace(ss.a, ss.b, np.eye(12), np.zeros((12, 2)))


def test_zero_current_run_equals_lsim_foh() -> None:
    """FOH plant == scipy.signal.lsim (linear interpolation of u) on the same model."""
    exc = make_excitation("bell412-noise", 2.0, 1000.0, seed=3)
    plant = _fixed_plant("foh")
    cfg = SimulationConfig(initial_state="rest")
    res = simulate(exc, PassiveController(0.0), cfg, plant=plant, engine="step")
    _, _, ref = scipy.signal.lsim(_reference_ss(), exc.inputs(), exc.time_s)
    scale = np.abs(ref).max(axis=0)
    # Reference: scipy's FOH lsim; both are exact discretisations, so rounding only.
    np.testing.assert_allclose(res.states / scale, ref / scale, rtol=0, atol=1e-9)


def test_zoh_equals_cont2discrete_dlsim() -> None:
    exc = make_excitation("bell412", 1.0, 1000.0)
    plant = _fixed_plant("zoh")
    res = simulate(exc, PassiveController(0.0), SimulationConfig(discretisation="zoh",
                   initial_state="rest"), plant=plant, engine="step")
    ss = _reference_ss()
    dss = scipy.signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), 1e-3, method="zoh")
    _, ref, _ = scipy.signal.dlsim((*dss[:4], 1e-3), exc.inputs(), t=exc.time_s)
    scale = np.abs(ref).max(axis=0)
    np.testing.assert_allclose(res.states / scale, ref / scale, rtol=0, atol=1e-10)


@pytest.mark.parametrize("discretisation", ["foh", "zoh"])
def test_steady_state_sine_matches_frequency_response(discretisation: str) -> None:
    """Head response to a floor sine after the transient == |H(f)| and phase (Eq. 2-16)."""
    f, amp = 5.0, 1.0
    exc = harmonic([f], [amp], 12.0, 1000.0)
    plant = _fixed_plant(discretisation)
    res = simulate(exc, PassiveController(0.0), SimulationConfig(
        discretisation=discretisation, initial_state="rest"), plant=plant)
    h = mre_seat_model(K_MRE, C_MRE).frequency_response([f])[0, 0]
    t = exc.time_s
    tail = t > 8.0  # transient decays with the slowest mode (~1 s)
    # a_head = |H| A sin(w t + angle H); fit sin/cos components by least squares
    w = 2 * np.pi * f
    basis = np.column_stack([np.sin(w * t[tail]), np.cos(w * t[tail])])
    coef, *_ = np.linalg.lstsq(basis, res.head_accel_m_per_s2[tail], rcond=None)
    measured = complex(coef[0], coef[1])  # = |H| A e^{j phase}
    expected = amp * h
    # FOH error ~ (w h)^2/12 = 8e-5; ZOH adds a half-step lag ~ w h / 2 = 0.016 rad.
    tol = 1e-3 if discretisation == "foh" else 2e-2
    assert abs(measured - expected) / abs(expected) < tol


def test_constant_engine_equals_step_engine() -> None:
    exc = make_excitation("noise", 3.0, 1000.0, seed=1)
    for current in (0.0, 1.3, 2.0):
        fast = simulate(exc, PassiveController(current))
        slow = simulate(exc, PassiveController(current), engine="step")
        assert fast.engine == "constant"
        assert slow.engine == "step"
        scale = np.abs(slow.states).max(axis=0)
        np.testing.assert_allclose(fast.states / scale, slow.states / scale, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast.accel_m_per_s2, slow.accel_m_per_s2, rtol=1e-9,
                                   atol=1e-9 * np.abs(slow.accel_m_per_s2).max())


def test_constant_current_states_equals_recursion() -> None:
    """The modal lfilter scan against the plain recursion z[k+1] = phi z + g0 u + g1 u'."""
    plant = _fixed_plant()
    level = plant.level_at(0.0, 10.0)
    rng = np.random.default_rng(0)
    u = rng.standard_normal((500, 2)) * 1e-3
    z0 = rng.standard_normal(12) * 1e-3
    ref = np.empty((500, 12))
    ref[0] = z0
    for k in range(499):
        ref[k + 1] = level.phi @ ref[k] + level.gamma0 @ u[k] + level.gamma1 @ u[k + 1]
    np.testing.assert_allclose(constant_current_states(level, u, z0), ref, rtol=0,
                               atol=1e-12 * np.abs(ref).max())


def test_euler_is_thesis_eq_5_14_and_its_stability() -> None:
    """Euler phi = I + dt A (Eq. 5-14); its spectral radius is max |1 + dt lambda(A)|."""
    plant = default_plant_for(SimulationConfig(discretisation="euler"), 1e-3)
    for current in (0.0, 2.0):
        level = plant.level_at(current, 10.0)
        a, _ = plant.continuous(level.stiffness_n_per_m, level.damping_n_s_per_m)
        np.testing.assert_allclose(level.phi, np.eye(12) + 1e-3 * a, rtol=0, atol=1e-15)
        expected = np.max(np.abs(1.0 + 1e-3 * np.linalg.eigvals(a)))
        assert level.spectral_radius == pytest.approx(expected, rel=1e-9)
    # Honest finding (docs/simulation.md): at 1 kHz Euler is unstable at 0 A (the stiff,
    # lightly damped 0.1 kg connector mode) and stable at 2 A.
    assert plant.level_at(0.0, 10.0).spectral_radius > 1.0
    assert plant.level_at(2.0, 10.0).spectral_radius < 1.0
    exc = make_excitation("bell412", 10.0, 1000.0)
    with pytest.raises(SimulationError, match="euler"):
        simulate(exc, PassiveController(0.0), SimulationConfig(discretisation="euler"))


def test_mre_force_and_connector_acceleration() -> None:
    """Connector acceleration includes the MRE force F = k (x0 - xc) + c (x0' - xc') (5-19)."""
    plant = _fixed_plant()
    rng = np.random.default_rng(2)
    z = rng.standard_normal((4, 12))
    u = rng.standard_normal((4, 2))
    acc = plant.accelerations(z, u, K_MRE, C_MRE)
    ss = mre_seat_model(K_MRE, C_MRE).state_space()
    np.testing.assert_allclose(acc, z @ ss.c.T + u @ ss.d.T, rtol=1e-12, atol=1e-9)


def test_plant_bad_inputs() -> None:
    with pytest.raises(ParameterError, match="discretisation='rk4' is unknown"):
        DiscretePlant(mre_seat_model(0, 0), FixedMre(1.0, 1.0), discretisation="rk4")
    with pytest.raises(ParameterError, match=r"dt_s=-0\.001"):
        DiscretePlant(mre_seat_model(0, 0), FixedMre(1.0, 1.0), dt_s=-1e-3)
    with pytest.raises(ParameterError, match=r"stiffness=-5\.0"):
        FixedMre(-5.0, 1.0)
    exc = make_excitation("bell412", 1.0, 500.0)
    with pytest.raises(ParameterError, match="differs from the plant step"):
        simulate(exc, PassiveController(0.0), plant=_fixed_plant())
    with pytest.raises(ParameterError, match="engine='fast' is unknown"):
        simulate(make_excitation("bell412", 1.0, 1000.0), PassiveController(0.0), engine="fast")


def test_default_plant_at_zero_current_equals_lsim_of_the_isolator_seat() -> None:
    """The packaged isolator at 0 A, 10 Hz (Eqs 4-20/4-21) == lsim of mre_seat_at_current."""
    from mreseat_plant.mre.suspension import mre_seat_at_current

    exc = make_excitation("noise", 2.0, 1000.0, seed=9)
    res = simulate(exc, PassiveController(0.0), SimulationConfig(initial_state="rest"))
    ss = mre_seat_at_current(0.0, 10.0).state_space()
    _, _, ref = scipy.signal.lsim((ss.a, ss.b, np.eye(12), np.zeros((12, 2))), exc.inputs(),
                                  exc.time_s)
    scale = np.abs(ref).max(axis=0)
    np.testing.assert_allclose(res.states / scale, ref / scale, rtol=0, atol=1e-9)
