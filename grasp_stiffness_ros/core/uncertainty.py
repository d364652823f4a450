# Copyright 2026 grasp_stiffness_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
First-order propagation of force/torque sensor noise to the stability index.

The index is ``lambda = lambda_min(K_idx)`` of the index matrix ``K_idx = sum_i K_i(w_i)`` (``S K
S`` for the scaled index, K for the raw one; docs/contact_mechanics.md §4.6), where finger i
contributes ``K_i`` through the chain wrench ``w_i`` -> intrinsic contact sensing (paper eq. 1-8)
-> Hertz/Mindlin/Lubkin coefficients (eq. 29-59) -> ``Ad K_c Ad^T`` (eq. 19). For a *simple*
eigenvalue with unit eigenvector v, first-order perturbation theory gives (Rayleigh; e.g. Golub &
Van Loan 2013, §8.1.2; Magnus 1985 for the derivative of a simple eigenvalue)

    ``d lambda = v^T dK_idx v``,  so  ``d lambda / d w_ij = v^T (d K_i / d w_ij) v``,

and with independent zero-mean noise of standard deviation ``sigma_ij`` on each of the six
components j of each finger's wrench (the usual linear propagation of variance, JCGM 100:2008
"GUM" eq. 10)

    ``sigma_lambda^2 = sum_ij (v^T (d K_i / d w_ij) v)^2 sigma_ij^2``.

The derivatives ``d K_i / d w_ij`` are central finite differences of a caller-supplied chain
``finger_stiffness(i, w) -> K_i`` (12 evaluations per finger, fewer when some sigma is 0). The
default step is ``h_ij = sigma_ij``: the difference quotient over +-1 sigma is what a linear
model of the index at the noise scale should reproduce, and it is robust to kinks far smaller
than the noise (a step of 1e-6 sigma would be dominated by them).

Validity (when the first-order sigma predicts the spread of the index):

* the noise is small against the loads it perturbs: ``|f_t|`` and ``|tau|`` well above the
  force/torque noise when partial slip is on (``kt ~ (1 - |f_t|/(mu P))^(1/3)`` is not
  differentiable at ``f_t = 0``, nor ``ktau`` at ``tau = 0``; there the spread is one-sided and
  this gives 0 for that component), and away from gross slip (``kt -> 0`` with infinite slope);
* ``lambda_min`` is simple and separated from ``lambda_2`` by much more than ``sigma_lambda``
  (a degenerate pair, as in a perfectly symmetric grasp, has no derivative: the index is then the
  smaller eigenvalue of the 2x2 block ``V^T dK V`` -- not handled here);
* the index matrix is a sum of per-finger terms: a fixed characteristic length L (an automatic
  L computed from the contact points couples the fingers and is not captured).

``test/test_uncertainty.py`` checks the prediction against 10 000-draw Monte Carlo runs on the
three bundled grasps (within 10 %; measured +1.5 %, -0.03 % and +1.3 %).

Cost (ad-hoc timeit, three fingers, on a heavily loaded shared 2-core machine where a bare
``math.hypot`` took 0.6 us): 36 ms per sample with the test's numpy chain called once per finger
(``vectorized=True``), 400 ms with one call per probe; nearly all of it is the chain itself. A
diagnostic for offline analysis or a low rate, not the 1 kHz path.
"""
from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    'IndexUncertainty',
    'index_gradient',
    'index_std',
    'index_std_from_gradient',
]


class IndexUncertainty(NamedTuple):
    """Result of :func:`index_std`."""

    #: Standard deviation of the index, in the index's unit (N/m scaled, or SI raw).
    std: float
    #: ``d lambda / d w_ij``, shape (F, 6): index unit per N (force) or per N m (torque);
    #: NaN rows for absent fingers.
    gradient: NDArray[np.float64]
    #: Each component's share of the variance, ``(g_ij sigma_ij)^2 / sigma_lambda^2``, (F, 6).
    share: NDArray[np.float64]


def index_std_from_gradient(gradient: ArrayLike, sigma: ArrayLike) -> float:
    """
    Return ``sqrt(sum_ij (g_ij sigma_ij)^2)`` (GUM eq. 10, independent inputs).

    Parameters
    ----------
    gradient : array_like, shape (F, 6)
        ``d lambda / d w_ij``; NaN entries (absent fingers) are skipped.
    sigma : array_like, shape (F, 6) or (6,)
        Noise standard deviations (N for force, N m for torque components).

    Returns
    -------
    float
        Standard deviation of the index.

    """
    g = np.asarray(gradient, dtype=float)
    s = np.broadcast_to(np.asarray(sigma, dtype=float), g.shape)
    t = g * s
    return float(math.sqrt(np.sum(np.where(np.isnan(t), 0.0, t * t))))


def index_gradient(finger_quadratic: Callable[[int, NDArray[np.float64]], ArrayLike],
                   wrenches: ArrayLike, sigma: ArrayLike, *,
                   steps: ArrayLike | None = None) -> NDArray[np.float64]:
    """
    Return ``d lambda / d w_ij = v^T (d K_i / d w_ij) v`` by central differences.

    The derivative of a simple eigenvalue (module docstring; Golub & Van Loan 2013 §8.1.2),
    ``(q_i(w_i + h e_j) - q_i(w_i - h e_j)) / (2 h)`` with ``q_i(w) = v^T K_i(w) v``: the
    quadratic form is all the eigenvalue needs, so the chain may return it directly (the
    pipeline's measures do, :mod:`measures`).

    Parameters
    ----------
    finger_quadratic : callable
        ``finger_quadratic(i, w) -> q``: ``v^T K_i(w) v`` for the wrenches ``w`` of shape
        (n, 6) of finger i, shape (n,), in the index matrix's unit.
    wrenches : array_like, shape (F, 6)
        Nominal wrenches ``[f; m]`` (N, N m); a row containing NaN marks an absent finger.
    sigma : array_like, shape (F, 6) or (6,)
        Noise standard deviations (N, N m); components with 0 are not evaluated.
    steps : array_like, shape (F, 6) or (6,), optional
        Central-difference steps; default ``sigma``.

    Returns
    -------
    numpy.ndarray, shape (F, 6)
        The gradient (index unit per N or per N m), 0 where not evaluated, NaN rows for
        absent fingers.

    """
    w = np.atleast_2d(np.asarray(wrenches, dtype=float))
    F = w.shape[0]
    s = np.broadcast_to(np.asarray(sigma, dtype=float), (F, 6))
    h = s if steps is None else np.broadcast_to(np.asarray(steps, dtype=float), (F, 6))
    grad = np.zeros((F, 6))
    for i in range(F):
        if np.any(np.isnan(w[i])):
            grad[i] = np.nan
            continue
        comps = [j for j in range(6) if h[i, j] > 0.0 and s[i, j] > 0.0]
        if not comps:
            continue
        probes = []
        for j in comps:
            e = np.zeros(6)
            e[j] = h[i, j]
            probes.extend((w[i] + e, w[i] - e))
        q = np.asarray(finger_quadratic(i, np.array(probes)), dtype=float)
        for k, j in enumerate(comps):
            grad[i, j] = (q[2 * k] - q[2 * k + 1]) / (2.0 * h[i, j])
    return grad


def index_std(finger_stiffness: Callable[[int, NDArray[np.float64]], ArrayLike],
              wrenches: ArrayLike, eigenvector: ArrayLike, sigma: ArrayLike, *,
              steps: ArrayLike | None = None, vectorized: bool = False) -> IndexUncertainty:
    """
    Return the first-order standard deviation of the index from per-axis wrench noise.

    ``sigma_lambda^2 = sum_ij (v^T (d K_i / d w_ij) v)^2 sigma_ij^2`` with central differences
    ``d K_i / d w_ij ~ (K_i(w_i + h e_j) - K_i(w_i - h e_j)) / (2 h)`` (module docstring; first-
    order eigenvalue perturbation, Golub & Van Loan 2013 §8.1.2; GUM eq. 10).

    Parameters
    ----------
    finger_stiffness : callable
        ``finger_stiffness(i, w) -> K_i``: finger i's contribution to the index matrix (6x6, in
        the index matrix's units and about its reference point) for the wrench ``w`` ``[f; m]``
        (N, N m; the pipeline's corrected sensor-frame wrench). With ``vectorized=True`` it is
        called once per finger with ``w`` of shape (n, 6) and must return shape (n, 6, 6).
    wrenches : array_like, shape (F, 6)
        Nominal wrenches; a row containing NaN marks an absent finger (skipped).
    eigenvector : array_like, shape (6,)
        Unit eigenvector of the smallest eigenvalue of the nominal index matrix.
    sigma : array_like, shape (F, 6) or (6,)
        Noise standard deviation per finger and component: force N, torque N m.
    steps : array_like, shape (F, 6) or (6,), optional
        Central-difference steps (same units); default ``sigma``. Components with a zero step
        or zero sigma are not evaluated.
    vectorized : bool, optional
        Call ``finger_stiffness`` once per finger with all perturbed wrenches stacked.

    Returns
    -------
    IndexUncertainty
        ``std`` (index unit), ``gradient`` (F, 6) and variance ``share`` (F, 6).

    """
    w = np.atleast_2d(np.asarray(wrenches, dtype=float))
    F = w.shape[0]
    v = np.asarray(eigenvector, dtype=float)
    v = v / np.linalg.norm(v)
    s = np.broadcast_to(np.asarray(sigma, dtype=float), (F, 6))

    def quadratic(i: int, probes: NDArray[np.float64]) -> NDArray[np.float64]:
        if vectorized:
            Ks = np.asarray(finger_stiffness(i, probes), dtype=float)
        else:
            Ks = np.array([np.asarray(finger_stiffness(i, p), dtype=float) for p in probes])
        return np.einsum('a,nab,b->n', v, Ks, v)  # v^T K v per probe

    grad = index_gradient(quadratic, w, s, steps=steps)
    std = index_std_from_gradient(grad, s)
    t = grad * s
    with np.errstate(invalid='ignore', divide='ignore'):
        share = np.where(std > 0.0, t * t / (std * std), 0.0)
    return IndexUncertainty(std, grad, share)
