"""
Contact stiffness matrices and the grasp stiffness matrix.

Paper eq. (19), (60), (A-31): parallel contacts add, ``K = sum_i Ad_i K_c,i Ad_i^T`` about the grasp
frame origin, with ``Ad = [[R, 0], [[p]x R, R]]`` (eq. 10). Each contact stiffness is diagonal in its
contact frame, so every contact is a set of independent springs along unit screws: a translation
spring along axis ``u`` through point ``p`` has the unit wrench screw ``g = [u; p x u]`` (the column
``Ad e_j``), a torsion spring about ``u`` has ``g = [0; u]``. Hence

.. math:: K = \\sum_j k_j g_j g_j^T = W \\, \\mathrm{diag}(k) \\, W^T,

which is what the hot paths evaluate (one product instead of 6x6 congruences). The two contact
models (DESIGN.md section 3):

* ``soft_finger`` (default): ``K_c = diag(kt, kt, kn, 0, 0, ktau)``, isotropic tangential stiffness.
* ``paper``: eq. (20) literally, ``K_c = J diag(kn, kt, ktau) J^T`` with one tangent axis (x). It
  makes every planar grasp singular (CONTACT_MECHANICS.md section 4.2).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .spatial import adjoint, transform_stiffness

MODELS = ('soft_finger', 'paper')

#: Eq. (20): J picks (z translation, x translation, z rotation) from the contact twist.
PAPER_J = np.zeros((6, 3))
PAPER_J[2, 0] = 1.0
PAPER_J[0, 1] = 1.0
PAPER_J[5, 2] = 1.0


def contact_stiffness_matrix(kn: ArrayLike, kt: ArrayLike, ktau: ArrayLike,
                             model: str = 'soft_finger') -> NDArray[np.float64]:
    """
    Contact stiffness in the contact frame (paper eq. 20 and its soft-finger correction).

    Parameters
    ----------
    kn, kt : array-like, shape (...)
        Normal and tangential stiffness, N/m.
    ktau : array-like, shape (...)
        Torsional stiffness, N*m/rad.
    model : {'soft_finger', 'paper'}
        ``soft_finger``: diag(kt, kt, kn, 0, 0, ktau); ``paper``: J diag(kn, kt, ktau) J^T.

    Returns
    -------
    K_c : ndarray, shape (..., 6, 6)
        Maps a contact-frame twist [translation; rotation] to a wrench [f; m].
    """
    kn, kt, ktau = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (kn, kt, ktau)))
    Kc = np.zeros(kn.shape + (6, 6))
    if model == 'soft_finger':
        Kc[..., 0, 0] = kt
        Kc[..., 1, 1] = kt
    elif model == 'paper':
        Kc[..., 0, 0] = kt
    else:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    Kc[..., 2, 2] = kn
    Kc[..., 5, 5] = ktau
    return Kc


def grasp_stiffness(R_contacts: ArrayLike, p_contacts: ArrayLike,
                    Kc: ArrayLike) -> NDArray[np.float64]:
    """
    Grasp stiffness about the grasp-frame origin, ``K = sum_i Ad_i K_c,i Ad_i^T`` (eq. 19, A-31).

    Parameters
    ----------
    R_contacts : array-like, shape (..., F, 3, 3)
        Contact-frame orientations in the grasp frame (columns x, y, z).
    p_contacts : array-like, shape (..., F, 3)
        Contact points in the grasp frame, m.
    Kc : array-like, shape (..., F, 6, 6)
        Contact stiffness matrices in their contact frames.

    Returns
    -------
    K : ndarray, shape (..., 6, 6)
        Grasp stiffness, blocks N/m, N/rad, N and N*m/rad.
    """
    Ad = adjoint(np.asarray(R_contacts, dtype=float), np.asarray(p_contacts, dtype=float))
    return transform_stiffness(Ad, np.asarray(Kc, dtype=float)).sum(axis=-3)


def spring_screws(R_contacts: ArrayLike, p_contacts: ArrayLike,
                  model: str = 'soft_finger') -> NDArray[np.float64]:
    """
    Unit wrench screws of every contact spring, the columns of W in ``K = W diag(k) W^T``.

    Parameters
    ----------
    R_contacts : array-like, shape (..., F, 3, 3)
        Contact frames in the grasp frame.
    p_contacts : array-like, shape (..., F, 3)
        Contact points in the grasp frame, m.
    model : {'soft_finger', 'paper'}
        ``soft_finger`` gives 4 springs per contact (x, y, z translation; z torsion) with
        stiffness (kt, kt, kn, ktau); ``paper`` gives 3 (x, z translation; z torsion) with
        (kt, kn, ktau).

    Returns
    -------
    W : ndarray, shape (..., 6, F * springs)
        Spring screws, contact-major order.
    """
    R = np.asarray(R_contacts, dtype=float)
    p = np.asarray(p_contacts, dtype=float)
    axes = (0, 1, 2) if model == 'soft_finger' else (0, 2)
    cols = []
    for a in axes:
        u = R[..., :, a]
        cols.append(np.concatenate([u, np.cross(p, u)], axis=-1))
    z = R[..., :, 2]
    cols.append(np.concatenate([np.zeros_like(z), z], axis=-1))
    W = np.stack(cols, axis=-2)  # (..., F, springs, 6)
    return np.swapaxes(W.reshape(W.shape[:-3] + (-1, 6)), -1, -2)


def spring_stiffnesses(kn: ArrayLike, kt: ArrayLike, ktau: ArrayLike,
                       model: str = 'soft_finger') -> NDArray[np.float64]:
    """
    Spring stiffness vector k matching :func:`spring_screws` (shape (..., F * springs)).

    Parameters
    ----------
    kn, kt, ktau : array-like, shape (..., F)
        Contact stiffness coefficients (N/m, N/m, N*m/rad).
    model : {'soft_finger', 'paper'}
        Contact model.
    """
    kn, kt, ktau = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (kn, kt, ktau)))
    parts = (kt, kt, kn, ktau) if model == 'soft_finger' else (kt, kn, ktau)
    k = np.stack(parts, axis=-1)
    return k.reshape(k.shape[:-2] + (-1,))


def stiffness_from_springs(W: ArrayLike, k: ArrayLike) -> NDArray[np.float64]:
    """
    Grasp stiffness ``K = W diag(k) W^T`` (eq. 19 with diagonal contact stiffness).

    Parameters
    ----------
    W : array-like, shape (..., 6, S)
        Spring screws.
    k : array-like, shape (..., S)
        Spring stiffnesses.

    Returns
    -------
    K : ndarray, shape (..., 6, 6)
    """
    W = np.asarray(W, dtype=float)
    k = np.asarray(k, dtype=float)
    return (W * k[..., None, :]) @ np.swapaxes(W, -1, -2)
