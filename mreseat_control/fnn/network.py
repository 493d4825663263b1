"""The Mamdani FNN of the PSO-FNN controller with its learning state (thesis section 5.5.1).

:class:`MamdaniFnn` holds what changes while the controller runs: the layer-5 weights and the
``O^4`` of the last evaluation (which the back-propagation step needs). It evaluates through
the reference (:mod:`mreseat_control.fnn.reference`) or through the fast kernel
(:mod:`mreseat_control.fnn.kernel`); both give the same numbers.

References
----------
.. [1] Thesis ch. 5, section 5.5.1, Eqs 5-21..5-31, Table 5.2, Figures 5.3-5.4.
"""

from __future__ import annotations

from collections.abc import Sequence

from mreseat_control.fnn.kernel import FastKernel, build_kernel
from mreseat_control.fnn.learning import THESIS_LEARNING_RATE, backpropagate, strength_sum
from mreseat_control.fnn.parameters import N_SETS, FnnParameters, MembershipSets
from mreseat_control.fnn.reference import FnnLayers, evaluate_layers
from mreseat_control.limits import limit_current
from mreseat_core.errors import ParameterError

__all__ = ["MamdaniFnn"]


class MamdaniFnn:
    """The five-layer Mamdani FNN of thesis Figure 5.4, with layer-5 back-propagation.

    Parameters
    ----------
    params
        Half ranges ``alpha``, ``beta`` and initial layer-5 weights.

    Notes
    -----
    :meth:`layers` and :meth:`raw_output` are the reference evaluation; :meth:`fast_raw_learn`
    (and :meth:`fast_raw`) give the fast kernel, which returns the same ``O^5`` and leaves the
    same weights and ``O^4``, to the last bit. :meth:`learn` is Eqs 5-28..5-31 on the ``O^4``
    of the last evaluation. The weight and ``O^4`` lists keep their identity for the life of
    the network (the kernels update them in place).
    """

    __slots__ = ("_kernels", "_last_o4", "_weights", "params", "sets")

    def __init__(self, params: FnnParameters | None = None) -> None:
        self.params = params or FnnParameters()
        self.sets = MembershipSets.from_parameters(self.params)
        self._weights: list[float] = [float(w) for w in self.params.output_weights]
        self._last_o4: list[float] = [0.0] * N_SETS
        self._last_o4[N_SETS // 2] = 1.0  # a valid O^4 before the first evaluation
        self._kernels: dict[float, FastKernel] = {}

    @property
    def weights(self) -> list[float]:
        """Layer-5 weights ``w_1..7`` [-]: the live list the kernels update (do not rebind)."""
        return self._weights

    @property
    def strengths(self) -> tuple[float, ...]:
        """``O^4`` of the last evaluation that kept it (:meth:`raw_output`, :meth:`fast_raw`)."""
        return tuple(self._last_o4)

    @property
    def _last_sum(self) -> float:
        """``sum O^4`` of the last kept evaluation (the denominator of Eqs 5-27, 5-30; read by
        ``tests/test_fast_closed_loop.py``)."""
        return strength_sum(self._last_o4)

    def set_weights(self, weights: Sequence[float]) -> None:
        """Overwrite the layer-5 weights in place (seven values [-])."""
        if len(weights) != N_SETS:
            msg = f"weights has {len(weights)} entries; expected {N_SETS} (one per set NB..PB)"
            raise ParameterError(msg)
        self._weights[:] = [float(w) for w in weights]

    def reset_weights(self) -> None:
        """Restore the layer-5 weights to ``params.output_weights``."""
        self.set_weights(self.params.output_weights)

    # -- reference ---------------------------------------------------------------------
    def layers(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float
               ) -> FnnLayers:
        """Outputs of layers 1-5 for one input pair (the reference; changes no state)."""
        return evaluate_layers(self.sets, self._weights, head_accel_m_per_s2,
                               relative_velocity_m_per_s)

    def raw_output(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float) -> float:
        """Unclamped layer-5 output ``O^5`` [A] (Eq. 5-27, the reference); keeps ``O^4``."""
        layers = self.layers(head_accel_m_per_s2, relative_velocity_m_per_s)
        self._last_o4[:] = layers.consequent_strengths
        return layers.output_a

    def output(self, head_accel_m_per_s2: float, relative_velocity_m_per_s: float) -> float:
        """Coil current command [A]: ``O^5`` clamped to ``[0, 2]`` A (section 5.4)."""
        return limit_current(self.raw_output(head_accel_m_per_s2, relative_velocity_m_per_s))

    def learn(self, desired_current_a: float, o5_a: float,
              learning_rate: float = THESIS_LEARNING_RATE) -> None:
        """One back-propagation step (Eqs 5-28..5-31) on the ``O^4`` of the last evaluation
        that kept it (:meth:`raw_output` or :meth:`fast_raw`)."""
        backpropagate(self._weights, self._last_o4, desired_current_a, o5_a, learning_rate)

    # -- fast kernel -------------------------------------------------------------------
    def fast_raw_learn(self, learning_rate: float = THESIS_LEARNING_RATE) -> FastKernel:
        """The fast kernel ``f(a4, v_r, desired=None) -> O^5`` [A] of this network.

        Without ``desired`` it is :meth:`raw_output` (it keeps ``O^4`` for :meth:`learn`);
        with it, :meth:`raw_output` followed by ``learn(desired, O^5, learning_rate)``, in
        one call. Same numbers to the last bit (``tests/test_fnn.py``). Built once per
        learning rate.
        """
        rate = float(learning_rate)
        kernel = self._kernels.get(rate)
        if kernel is None:
            kernel = self._kernels[rate] = build_kernel(self.sets, self._weights,
                                                        self._last_o4, rate)
        return kernel

    def fast_raw(self) -> FastKernel:
        """The fast kernel for evaluations without learning: ``f(a4, v_r) -> O^5`` [A].

        :meth:`fast_raw_learn`'s kernel, to be called without ``desired``: the command half
        of a split step, whose :meth:`learn` follows later.
        """
        return self.fast_raw_learn()
