"""The learned policy's network: a one-hidden-layer perceptron (or a logistic model) in numpy.

``p(x) = sigmoid(w_out . tanh(W1 s(x) + b1) + b_out)`` with ``s(x) = (x - mean) / scale``
the standardised features (``hidden = 0``: ``p = sigmoid(w_out . s(x) + b_out)``, logistic
regression). ``p`` estimates the limit's current as a share of the coil's maximum: the
target of a record is ``y = I_limit / I_max`` in ``[0, 1]`` (the limit is nearly bang-bang,
0 or 2 A, so ``y`` is nearly an on/off label and ``p`` its probability).

Fit (:func:`fit_network`): the mean binary cross-entropy with soft labels,
``L = sum_k v_k [softplus(z_k) - y_k z_k] + l2 / 2 (|W1|^2 + |w_out|^2)`` (``v_k`` sample
weights summing to one), whose minimiser over a rich enough model is ``p = E[y | x]``;
exact gradient by back-propagation; ``scipy.optimize.minimize(method="L-BFGS-B")`` from a
seeded random start (``W1 ~ N(0, 1/D)``, ``w_out ~ N(0, 1/H)``), so a fit is reproducible
from its seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from mreseat_core.errors import ParameterError

__all__ = ["FitOutcome", "PolicyNetwork", "fit_network", "standardisation"]


@dataclass(frozen=True, slots=True)
class PolicyNetwork:
    """Weights of the policy (module docstring); arrays are float64."""

    mean: NDArray[np.float64]
    """Feature means (D,)."""
    scale: NDArray[np.float64]
    """Feature scales (D,), positive."""
    w1: NDArray[np.float64]
    """Hidden weights (H, D); (0, D) for the logistic model."""
    b1: NDArray[np.float64]
    """Hidden biases (H,)."""
    w_out: NDArray[np.float64]
    """Output weights (H,), or (D,) for the logistic model."""
    b_out: float

    def __post_init__(self) -> None:
        d = self.mean.shape[0]
        h = self.w1.shape[0]
        shapes_ok = (self.mean.shape == (d,) and self.scale.shape == (d,)
                     and self.w1.shape == (h, d) and self.b1.shape == (h,)
                     and self.w_out.shape == ((h,) if h else (d,)))
        if not shapes_ok:
            msg = (f"network shapes mean {self.mean.shape}, scale {self.scale.shape}, w1 "
                   f"{self.w1.shape}, b1 {self.b1.shape}, w_out {self.w_out.shape} do not fit "
                   "together; expected (D,), (D,), (H, D), (H,), (H,) or (D,) for H = 0")
            raise ParameterError(msg)
        arrays = (self.mean, self.scale, self.w1, self.b1, self.w_out)
        if not all(np.all(np.isfinite(a)) for a in arrays) or not np.isfinite(self.b_out):
            msg = "network weights must be finite; got a NaN or infinite value"
            raise ParameterError(msg)
        if np.any(self.scale <= 0.0):
            msg = f"feature scales must be positive; got {self.scale[self.scale <= 0.0]}"
            raise ParameterError(msg)

    @property
    def n_features(self) -> int:
        """D."""
        return int(self.mean.shape[0])

    @property
    def hidden(self) -> int:
        """H (0: logistic)."""
        return int(self.w1.shape[0])

    def logits(self, features: NDArray[np.float64]) -> NDArray[np.float64]:
        """``z`` for feature rows (N, D) -> (N,)."""
        s = (np.asarray(features, dtype=float) - self.mean) / self.scale
        if self.hidden == 0:
            return np.asarray(s @ self.w_out + self.b_out, dtype=float)
        return np.asarray(np.tanh(s @ self.w1.T + self.b1) @ self.w_out + self.b_out,
                          dtype=float)

    def share(self, features: NDArray[np.float64]) -> NDArray[np.float64]:
        """``p = sigmoid(z)`` in ``[0, 1]`` for feature rows (N, D)."""
        return np.asarray(0.5 * (1.0 + np.tanh(0.5 * self.logits(features))), dtype=float)


def standardisation(features: NDArray[np.float64], weights: NDArray[np.float64]
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Weighted mean and standard deviation of each feature column (a constant column: 1)."""
    mean = weights @ features
    var = weights @ (features - mean) ** 2
    scale = np.sqrt(var)
    scale[~(scale > 1e-12 * (1.0 + np.abs(mean)))] = 1.0
    return mean, scale


@dataclass(frozen=True, slots=True)
class FitOutcome:
    """A fitted network and how the fit went."""

    network: PolicyNetwork
    loss: float
    """Final value of the regularised loss."""
    iterations: int
    converged: bool
    message: str


def _unpack(theta: NDArray[np.float64], d: int, h: int
            ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]:
    if h == 0:
        return np.zeros((0, d)), np.zeros(0), theta[:d], float(theta[d])
    w1 = theta[:h * d].reshape(h, d)
    b1 = theta[h * d:h * d + h]
    w_out = theta[h * d + h:h * d + 2 * h]
    return w1, b1, w_out, float(theta[-1])


def fit_network(features: NDArray[np.float64], targets: NDArray[np.float64], *,
                hidden: int = 16, l2: float = 1e-4, seed: int = 0, max_iter: int = 500,
                sample_weights: NDArray[np.float64] | None = None) -> FitOutcome:
    """Fit :class:`PolicyNetwork` to ``targets`` in ``[0, 1]`` (module docstring).

    Raises
    ------
    ParameterError
        Mismatched shapes, targets outside ``[0, 1]``, non-finite features, negative
        ``hidden`` or ``l2``.
    """
    x = np.asarray(features, dtype=float)
    y = np.asarray(targets, dtype=float)
    if x.ndim != 2 or y.shape != (x.shape[0],) or x.shape[0] == 0:
        msg = (f"features {x.shape} and targets {y.shape} do not match; expected (N, D) and "
               "(N,) with N >= 1")
        raise ParameterError(msg)
    if not np.all(np.isfinite(x)):
        msg = "features hold NaN or infinite values; expected finite measurements"
        raise ParameterError(msg)
    if np.any(~np.isfinite(y)) or np.any(y < 0.0) or np.any(y > 1.0):
        msg = f"targets range {np.nanmin(y)}..{np.nanmax(y)}; expected shares in [0, 1]"
        raise ParameterError(msg)
    if int(hidden) != hidden or hidden < 0:
        msg = f"hidden={hidden!r} is out of range; expected an integer >= 0"
        raise ParameterError(msg)
    if not l2 >= 0.0:
        msg = f"l2={l2!r} is out of range; expected >= 0"
        raise ParameterError(msg)
    n, d = x.shape
    h = int(hidden)
    v = (np.full(n, 1.0 / n) if sample_weights is None
         else np.asarray(sample_weights, dtype=float) / float(np.sum(sample_weights)))
    mean, scale = standardisation(x, v)
    s = (x - mean) / scale
    rng = np.random.default_rng(seed)
    if h == 0:
        theta0 = np.r_[rng.normal(0.0, 1.0 / np.sqrt(d), d), 0.0]
    else:
        theta0 = np.r_[rng.normal(0.0, 1.0 / np.sqrt(d), h * d), np.zeros(h),
                       rng.normal(0.0, 1.0 / np.sqrt(h), h), 0.0]

    def loss_and_grad(theta: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        w1, b1, w_out, b_out = _unpack(theta, d, h)
        if h == 0:
            z = s @ w_out + b_out
        else:
            act = np.tanh(s @ w1.T + b1)
            z = act @ w_out + b_out
        loss = float(v @ (np.logaddexp(0.0, z) - y * z))
        dz = v * (0.5 * (1.0 + np.tanh(0.5 * z)) - y)
        if h == 0:
            grad = np.r_[s.T @ dz + l2 * w_out, dz.sum()]
            return loss + 0.5 * l2 * float(w_out @ w_out), grad
        dpre = np.outer(dz, w_out) * (1.0 - act * act)
        g_w1 = dpre.T @ s + l2 * w1
        grad = np.r_[g_w1.ravel(), dpre.sum(axis=0), act.T @ dz + l2 * w_out, dz.sum()]
        reg = 0.5 * l2 * (float(np.sum(w1 * w1)) + float(w_out @ w_out))
        return loss + reg, grad

    res = scipy.optimize.minimize(loss_and_grad, theta0, jac=True, method="L-BFGS-B",
                                  options={"maxiter": int(max_iter)})
    w1, b1, w_out, b_out = _unpack(np.asarray(res.x, dtype=float), d, h)
    net = PolicyNetwork(mean=mean, scale=scale, w1=w1.copy(), b1=b1.copy(),
                        w_out=w_out.copy(), b_out=b_out)
    return FitOutcome(net, float(res.fun), int(res.nit), bool(res.success), str(res.message))
