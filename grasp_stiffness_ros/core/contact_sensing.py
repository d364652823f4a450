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
Intrinsic contact sensing on an ellipsoidal fingertip (paper eq. 1-8).

From the wrench ``(f, m)`` measured by a fingertip force/torque sensor, find the contact centroid
``c``, the outward fingertip normal ``n``, the normal force ``P``, the tangential force ``f_t``
and the spin moment ``tau`` of a soft-finger contact (Bicchi, Salisbury & Brock 1993, IJRR
12(3)): ``f = f_c`` and ``m = tau n + c x f`` with ``c`` on the fingertip ellipsoid (paper
eq. 4-5).

Method: the continuous t-form of ``docs/contact_mechanics.md`` section 2.3. With the ellipsoid
mapped to the unit sphere (``c' = A (c - o)``, ``f' = A f / det A``, ``m' = A^-1 (m - o x f)``),
``t = f'.c'`` solves ``t^4 + (M - F) t^2 - s^2 = 0`` (``F = |f'|^2``, ``M = |m'|^2``,
``s = f'.m'``); the physical root is ``t < 0`` (the object pushes into the fingertip, ``f.n < 0``).
Then ``K = s / t`` and ``c' = (K m' + f' x m' + t f') / (K^2 + F)``. The form is evaluated without
cancellation and is exactly continuous into the torsion-free point contact (``s = 0``, ``K = 0``);
Bicchi's K-first sign form (0/0 at ``f.m = 0``) is never used.

Inputs are the wrench the *object applies on the fingertip*, in the sensor frame, moment about the
sensor origin (``wrench_sign`` and tare already applied), in N and N m. Two paths give the same
numbers: :func:`sense_contact` (pure Python floats, the 1 kHz per-finger fast path) and
:func:`sense_contacts` (vectorised numpy over N samples).

Status conventions (strings of :data:`~grasp_stiffness_ros.core.conventions.STATUS_CODES`),
tested in this order:

1. ``'bad_input'``: a NaN/Inf component, ``|f| > max_force`` or ``|m| > max_torque``, or an
   invalid ``facing`` (zero length or not finite).
2. ``'no_contact'``: ``|f| < min_force``.
3. ``'inconsistent'``: ``t^2 <= T_MIN_REL^2 F`` (force nearly tangent to the surface, on a sphere
   ``|f_t| / P >= ~20``, or ``|m_o| >= R |f|`` with ``f.m = 0``: the line of action misses the
   tip), or a non-finite solution, or a moment residual above ``RESIDUAL_RTOL (|m| + (|o| +
   r_max) |f|)``.
4. ``'no_contact'``: ``P < min_force``.
5. Region check (only when ``facing`` is given): ``ok`` if ``n . facing >= cos(half_angle)``;
   otherwise ``'sign_inverted'`` if the solution for ``(-f, -m)`` has its normal in that cap,
   else ``'inconsistent'`` (also for every such sample when ``half_angle`` is NaN or infinite).

Outputs by status: ``'ok'``: everything finite. ``'no_contact'``: ``point`` and ``normal`` NaN,
``normal_force = 0.0``, ``tangential_force = (0, 0, 0)``, ``torsion = 0.0``, ``residual`` NaN
(no load is transmitted, so no stiffness). ``'inconsistent'``, ``'sign_inverted'``,
``'bad_input'``: every float output is NaN. No function here raises for any float input
(NaN, Inf, 0, 1e300); only a wrongly shaped argument raises.

The module's ~600 lines are earned and kept together on purpose: it is one method written twice,
a float twin (the 1 kHz path, where numpy's per-call overhead would exceed the whole budget) and a
numpy twin, which must give the same numbers (``test/test_contact_sensing.py``) and follow the
status rules above in the same order; split apart, every change to one twin would have to be
mirrored in a file the reviewer does not have open.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Sequence

import numpy as np

from .conventions import STATUS_CODES, STATUS_NAMES
from .fingertip import Fingertip

__all__ = [
    'ContactEstimate', 'BatchContacts', 'sense_contact', 'sense_contacts', 'T_MIN_REL',
    'RESIDUAL_RTOL', 'DEFAULT_MAX_FORCE', 'DEFAULT_MAX_TORQUE',
]

#: Smallest accepted ``|t| / sqrt(F)`` (on a sphere ``P / |f|``): below it the force is tangent.
T_MIN_REL = 0.05
#: Relative tolerance of the moment-balance residual (the closed form is exact to round-off).
RESIDUAL_RTOL = 1e-6
#: Default ``max_force`` [N]: a larger force is ``'bad_input'``.
DEFAULT_MAX_FORCE = 2000.0
#: Default ``max_torque`` [N m]: a larger moment is ``'bad_input'``.
DEFAULT_MAX_TORQUE = 200.0

_T_MIN2 = T_MIN_REL * T_MIN_REL
_INF = math.inf
_NAN = math.nan
_NAN3 = (_NAN, _NAN, _NAN)
_OK = STATUS_CODES['ok']
_NO_CONTACT = STATUS_CODES['no_contact']
_INCONSISTENT = STATUS_CODES['inconsistent']
_SIGN_INVERTED = STATUS_CODES['sign_inverted']
_BAD_INPUT = STATUS_CODES['bad_input']


@dataclass(frozen=True)
class ContactEstimate:
    """
    Result of intrinsic contact sensing for one finger and one sample.

    Parameters
    ----------
    status : str
        One of ``'ok'``, ``'no_contact'``, ``'inconsistent'``, ``'sign_inverted'``,
        ``'bad_input'`` (:data:`~grasp_stiffness_ros.core.conventions.STATUS_CODES`).
    point : tuple of float, shape (3,)
        Contact centroid ``c`` in the sensor frame [m] (NaN unless ok).
    normal : tuple of float, shape (3,)
        Outward unit fingertip normal ``n`` at ``c``, pointing into the object (NaN unless ok).
    normal_force : float
        ``P = -f.n >= 0`` [N]; 0.0 for ``'no_contact'``, NaN for the other non-ok statuses.
    tangential_force : tuple of float, shape (3,)
        ``f_t = f + P n`` in the sensor frame [N]; zeros for ``'no_contact'``, else NaN unless ok.
    torsion : float
        Spin moment ``tau = (m - c x f).n`` about the outward normal [N m]; 0.0 for
        ``'no_contact'``, else NaN unless ok.
    residual : float
        Moment-balance residual ``|m - c x f - tau n|`` [N m] (NaN unless ok).

    """

    status: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    normal_force: float
    tangential_force: tuple[float, float, float]
    torsion: float
    residual: float

    @property
    def ok(self) -> bool:
        """
        Whether the estimate is usable.

        Returns
        -------
        bool
            True when ``status == 'ok'``.

        """
        return self.status == 'ok'


_BAD = ContactEstimate('bad_input', _NAN3, _NAN3, _NAN, _NAN3, _NAN, _NAN)
_NONE = ContactEstimate('no_contact', _NAN3, _NAN3, 0.0, (0.0, 0.0, 0.0), 0.0, _NAN)
_INCONS = ContactEstimate('inconsistent', _NAN3, _NAN3, _NAN, _NAN3, _NAN, _NAN)
_SIGN = ContactEstimate('sign_inverted', _NAN3, _NAN3, _NAN, _NAN3, _NAN, _NAN)
_new_estimate = object.__new__


def _make_ok(point: tuple[float, float, float], normal: tuple[float, float, float],
             normal_force: float, tangential_force: tuple[float, float, float],
             torsion: float, residual: float) -> ContactEstimate:
    """
    Build an ``'ok'`` :class:`ContactEstimate` without the frozen-dataclass ``__init__`` cost.

    Parameters
    ----------
    point : tuple of float, shape (3,)
        Contact centroid [m].
    normal : tuple of float, shape (3,)
        Outward unit normal.
    normal_force : float
        ``P`` [N].
    tangential_force : tuple of float, shape (3,)
        ``f_t`` [N].
    torsion : float
        ``tau`` [N m].
    residual : float
        Moment residual [N m].

    Returns
    -------
    ContactEstimate
        Equal to ``ContactEstimate('ok', point, normal, ...)``.

    """
    est = _new_estimate(ContactEstimate)
    est.__dict__.update(status='ok', point=point, normal=normal, normal_force=normal_force,
                        tangential_force=tangential_force, torsion=torsion, residual=residual)
    return est


def sense_contact(force: Sequence[float], torque: Sequence[float], fingertip: Fingertip, *,
                  min_force: float, facing: Sequence[float] | None = None,
                  half_angle: float = math.pi / 2, max_force: float = DEFAULT_MAX_FORCE,
                  max_torque: float = DEFAULT_MAX_TORQUE) -> ContactEstimate:
    """
    Intrinsic contact sensing of one wrench, scalar fast path (paper eq. 1-8).

    Soft-finger contact on the ellipsoid of paper eq. (7)-(8) by the closed t-form of
    docs/contact_mechanics.md §2.3 (Bicchi, Salisbury & Brock 1993, IJRR 12(3), eq. 4-5 there
    solved without the K-first sign singularity). Pure Python floats and the ``math`` module only.
    See the module docstring for the status order and the outputs of each status.

    Parameters
    ----------
    force : sequence of float, shape (3,)
        Force ``f`` the object applies on the fingertip, sensor frame [N].
    torque : sequence of float, shape (3,)
        Moment ``m`` of that wrench about the sensor origin, sensor frame [N m].
    fingertip : Fingertip
        Fingertip ellipsoid in the sensor frame [m].
    min_force : float
        ``min_contact_force`` [N]: ``|f|`` or ``P`` below it is ``'no_contact'``.
    facing : sequence of float, shape (3,), optional
        Direction the usable fingertip surface faces, sensor frame (normalised here). None skips
        the region and sign check.
    half_angle : float, optional
        Half-angle of the usable cap of outward normals about ``facing`` [rad]; default pi/2.
    max_force : float, optional
        ``|f|`` above it is ``'bad_input'`` [N]; default 2000.
    max_torque : float, optional
        ``|m|`` above it is ``'bad_input'`` [N m]; default 200.

    Returns
    -------
    ContactEstimate
        Status and contact quantities; never raises for any float input.

    Raises
    ------
    ValueError, TypeError
        Only if ``force``, ``torque`` or ``facing`` is not a sequence of three numbers.

    """
    fx, fy, fz = force
    mx, my, mz = torque
    try:
        fx = float(fx)
        fy = float(fy)
        fz = float(fz)
        mx = float(mx)
        my = float(my)
        mz = float(mz)
    except OverflowError:
        return _BAD
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    mn = math.sqrt(mx * mx + my * my + mz * mz)
    if not (fn <= max_force and mn <= max_torque and fn + mn < _INF):
        return _BAD
    if facing is not None:
        ux, uy, uz = facing
        try:
            ux = float(ux)
            uy = float(uy)
            uz = float(uz)
        except OverflowError:
            return _BAD
        un = math.sqrt(ux * ux + uy * uy + uz * uz)
        if not (0.0 < un < _INF):
            return _BAD
    if fn < min_force:
        return _NONE
    try:
        ox, oy, oz, a, b, c, bc, ac, ab, ia, ib, ic, rmax, onorm = fingertip._scalars
        # Moment about the centre, m_o = m - o x f; unit-sphere map (section 2.3 step 2).
        mox = mx - (oy * fz - oz * fy)
        moy = my - (oz * fx - ox * fz)
        moz = mz - (ox * fy - oy * fx)
        gx = bc * fx
        gy = ac * fy
        gz = ab * fz
        hx = a * mox
        hy = b * moy
        hz = c * moz
        big_f = gx * gx + gy * gy + gz * gz
        s = gx * hx + gy * hy + gz * hz
        d = big_f - (hx * hx + hy * hy + hz * hz)
        root = math.sqrt(d * d + 4.0 * s * s)
        # t^2 without cancellation (section 2.3 steps 3 and 5).
        if d >= 0.0:
            t2 = 0.5 * (d + root)
        else:
            t2 = 2.0 * s * s / (root - d)
        if not (t2 > _T_MIN2 * big_f):
            return _INCONS
        t = -math.sqrt(t2)
        k = s / t
        inv_den = 1.0 / (k * k + big_f)
        # c' = (K m' + f' x m' + t f') / (K^2 + F), split as (u +- v) for the negated wrench.
        ux_ = gy * hz - gz * hy
        uy_ = gz * hx - gx * hz
        uz_ = gx * hy - gy * hx
        vx = k * hx + t * gx
        vy = k * hy + t * gy
        vz = k * hz + t * gz
        px = (ux_ + vx) * inv_den
        py = (uy_ + vy) * inv_den
        pz = (uz_ + vz) * inv_den
        q = math.sqrt(px * px + py * py + pz * pz)
        if not (q > 0.0):
            return _INCONS
        q = 1.0 / q
        px *= q
        py *= q
        pz *= q
        # Back to the fingertip: d = A^-1 c', n ~ A c' (section 2.3 step 4).
        dx = a * px
        dy = b * py
        dz = c * pz
        nx = px * ia
        ny = py * ib
        nz = pz * ic
        q = math.sqrt(nx * nx + ny * ny + nz * nz)
        if not (q > 0.0):
            return _INCONS
        q = 1.0 / q
        nx *= q
        ny *= q
        nz *= q
        # Spin moment and residual from m - c x f = m_o - d x f.
        wx = mox - (dy * fz - dz * fy)
        wy = moy - (dz * fx - dx * fz)
        wz = moz - (dx * fy - dy * fx)
        tau = wx * nx + wy * ny + wz * nz
        rx = wx - tau * nx
        ry = wy - tau * ny
        rz = wz - tau * nz
        res = math.sqrt(rx * rx + ry * ry + rz * rz)
        if not (res <= RESIDUAL_RTOL * (mn + (onorm + rmax) * fn)):
            return _INCONS
        p = -(fx * nx + fy * ny + fz * nz)
        if p < min_force:
            return _NONE
        if facing is not None:
            cos_half = math.cos(half_angle) * un if abs(half_angle) < _INF else _NAN
            if not (nx * ux + ny * uy + nz * uz >= cos_half):
                # Solution for (-f, -m): same t and K, c' = (u - v) / (K^2 + F).
                px = (ux_ - vx) * ia
                py = (uy_ - vy) * ib
                pz = (uz_ - vz) * ic
                q = math.sqrt(px * px + py * py + pz * pz)
                if px * ux + py * uy + pz * uz >= cos_half * q:
                    return _SIGN
                return _INCONS
        return _make_ok((ox + dx, oy + dy, oz + dz), (nx, ny, nz), p,
                        (fx + p * nx, fy + p * ny, fz + p * nz), tau, res)
    except (ArithmeticError, ValueError):
        # Only reachable through underflow/overflow corner cases (e.g. min_force = 0 with a
        # subnormal force, half_angle = inf): never raise, report that nothing fits.
        return _INCONS


@dataclass
class BatchContacts:
    """
    Contact sensing results for N samples of one finger (same numbers as :func:`sense_contact`).

    Parameters
    ----------
    status : numpy.ndarray, shape (N,), int8
        Status codes of :data:`~grasp_stiffness_ros.core.conventions.STATUS_CODES`.
    point : numpy.ndarray, shape (N, 3)
        Contact centroids in the sensor frame [m].
    normal : numpy.ndarray, shape (N, 3)
        Outward unit normals.
    normal_force : numpy.ndarray, shape (N,)
        ``P`` [N].
    tangential_force : numpy.ndarray, shape (N, 3)
        ``f_t`` in the sensor frame [N].
    torsion : numpy.ndarray, shape (N,)
        Spin moment about the outward normal [N m].
    residual : numpy.ndarray, shape (N,)
        Moment-balance residual [N m].

    Notes
    -----
    Non-ok rows hold the same NaN/zero conventions as :class:`ContactEstimate`.

    """

    status: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    torsion: np.ndarray
    residual: np.ndarray

    def __len__(self) -> int:
        """
        Return the number of samples.

        Returns
        -------
        int
            N.

        """
        return int(self.status.shape[0])

    @property
    def ok(self) -> np.ndarray:
        """
        Mask of usable samples.

        Returns
        -------
        numpy.ndarray, shape (N,), bool
            ``status == STATUS_CODES['ok']``.

        """
        return self.status == _OK

    def estimate(self, i: int) -> ContactEstimate:
        """
        One sample as a :class:`ContactEstimate`.

        Parameters
        ----------
        i : int
            Sample index.

        Returns
        -------
        ContactEstimate
            The i-th row, with tuples of Python floats.

        """
        return ContactEstimate(
            STATUS_NAMES[int(self.status[i])], tuple(self.point[i].tolist()),
            tuple(self.normal[i].tolist()), float(self.normal_force[i]),
            tuple(self.tangential_force[i].tolist()), float(self.torsion[i]),
            float(self.residual[i]))


def _as_samples(values: Any, name: str) -> np.ndarray:
    """
    Convert to a float64 (N, 3) array.

    Parameters
    ----------
    values : array_like, shape (N, 3)
        Input samples.
    name : str
        Argument name for the error message.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        float64 copy-free view where possible.

    Raises
    ------
    ValueError
        If the shape is not (N, 3).

    """
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f'{name}: expected shape (N, 3) (got {arr.shape})')
    return arr


def sense_contacts(forces: Any, torques: Any, fingertip: Fingertip, *, min_force: float,
                   facing: Sequence[float] | None = None, half_angle: float = math.pi / 2,
                   max_force: float = DEFAULT_MAX_FORCE,
                   max_torque: float = DEFAULT_MAX_TORQUE) -> BatchContacts:
    """
    Intrinsic contact sensing of N wrenches, vectorised (paper eq. 1-8).

    The same closed t-form, the same operation order and the same status rules as
    :func:`sense_contact` (Bicchi, Salisbury & Brock 1993, IJRR 12(3); docs/contact_mechanics.md
    section 2.3), evaluated with numpy over all samples at once (no Python loop over N).

    Parameters
    ----------
    forces : array_like, shape (N, 3)
        Forces the object applies on the fingertip, sensor frame [N].
    torques : array_like, shape (N, 3)
        Moments about the sensor origin, sensor frame [N m].
    fingertip : Fingertip
        Fingertip ellipsoid in the sensor frame [m].
    min_force : float
        ``min_contact_force`` [N].
    facing : sequence of float, shape (3,), optional
        Direction the usable fingertip surface faces (sensor frame); None skips the check.
    half_angle : float, optional
        Half-angle of the usable cap [rad]; default pi/2.
    max_force : float, optional
        ``|f|`` limit of ``'bad_input'`` [N]; default 2000.
    max_torque : float, optional
        ``|m|`` limit of ``'bad_input'`` [N m]; default 200.

    Returns
    -------
    BatchContacts
        Per-sample status codes and contact quantities.

    Raises
    ------
    ValueError
        Only if the arrays are not both of shape (N, 3), or ``facing`` is not three numbers.

    """
    f_all = _as_samples(forces, 'forces')
    m_all = _as_samples(torques, 'torques')
    if f_all.shape != m_all.shape:
        raise ValueError(f'forces and torques differ in shape ({f_all.shape} vs {m_all.shape})')
    n_samples = f_all.shape[0]
    ox, oy, oz, a, b, c, bc, ac, ab, ia, ib, ic, rmax, onorm = fingertip._scalars
    with np.errstate(all='ignore'):
        fx, fy, fz = np.ascontiguousarray(f_all.T)
        mx, my, mz = np.ascontiguousarray(m_all.T)
        fn = np.sqrt(fx * fx + fy * fy + fz * fz)
        mn = np.sqrt(mx * mx + my * my + mz * mz)
        status = np.full(n_samples, _OK, dtype=np.int8)
        bad = ~((fn <= max_force) & (mn <= max_torque) & (fn + mn < _INF))
        if facing is not None:
            fac = np.asarray(facing, dtype=float)
            if fac.shape != (3,):
                raise ValueError(f'facing: expected shape (3,) (got {fac.shape})')
            ux, uy, uz = (float(v) for v in fac)
            un = math.sqrt(ux * ux + uy * uy + uz * uz)
            if not (0.0 < un < _INF):
                bad[:] = True
        free = ~bad
        none1 = free & (fn < min_force)
        live = free & ~none1

        mox = mx - (oy * fz - oz * fy)
        moy = my - (oz * fx - ox * fz)
        moz = mz - (ox * fy - oy * fx)
        gx = bc * fx
        gy = ac * fy
        gz = ab * fz
        hx = a * mox
        hy = b * moy
        hz = c * moz
        big_f = gx * gx + gy * gy + gz * gz
        s = gx * hx + gy * hy + gz * hz
        d = big_f - (hx * hx + hy * hy + hz * hz)
        root = np.sqrt(d * d + 4.0 * s * s)
        t2 = np.where(d >= 0.0, 0.5 * (d + root), 2.0 * s * s / (root - d))
        fits = t2 > _T_MIN2 * big_f
        t = -np.sqrt(t2)
        k = s / t
        inv_den = 1.0 / (k * k + big_f)
        ux_ = gy * hz - gz * hy
        uy_ = gz * hx - gx * hz
        uz_ = gx * hy - gy * hx
        vx = k * hx + t * gx
        vy = k * hy + t * gy
        vz = k * hz + t * gz
        px = (ux_ + vx) * inv_den
        py = (uy_ + vy) * inv_den
        pz = (uz_ + vz) * inv_den
        q = np.sqrt(px * px + py * py + pz * pz)
        fits &= q > 0.0
        q = 1.0 / q
        px *= q
        py *= q
        pz *= q
        dx = a * px
        dy = b * py
        dz = c * pz
        nx = px * ia
        ny = py * ib
        nz = pz * ic
        q = np.sqrt(nx * nx + ny * ny + nz * nz)
        fits &= q > 0.0
        q = 1.0 / q
        nx *= q
        ny *= q
        nz *= q
        wx = mox - (dy * fz - dz * fy)
        wy = moy - (dz * fx - dx * fz)
        wz = moz - (dx * fy - dy * fx)
        tau = wx * nx + wy * ny + wz * nz
        rx = wx - tau * nx
        ry = wy - tau * ny
        rz = wz - tau * nz
        res = np.sqrt(rx * rx + ry * ry + rz * rz)
        fits &= res <= RESIDUAL_RTOL * (mn + (onorm + rmax) * fn)
        p = -(fx * nx + fy * ny + fz * nz)
        incons = live & ~fits
        solved = live & fits
        none2 = solved & (p < min_force)
        ok = solved & ~none2
        sign = np.zeros(n_samples, dtype=bool)
        if facing is not None:
            cos_half = math.cos(half_angle) * un if abs(half_angle) < _INF else _NAN
            outside = ok & ~(nx * ux + ny * uy + nz * uz >= cos_half)
            if outside.any():
                px = (ux_ - vx) * ia
                py = (uy_ - vy) * ib
                pz = (uz_ - vz) * ic
                q = np.sqrt(px * px + py * py + pz * pz)
                neg_in = px * ux + py * uy + pz * uz >= cos_half * q
                sign = outside & neg_in
                incons |= outside & ~neg_in
                ok &= ~outside
        none = none1 | none2
        status[bad] = _BAD_INPUT
        status[none] = _NO_CONTACT
        status[incons] = _INCONSISTENT
        status[sign] = _SIGN_INVERTED

        not_ok = ~ok
        point = np.stack((ox + dx, oy + dy, oz + dz), axis=-1)
        normal = np.stack((nx, ny, nz), axis=-1)
        tangential = np.stack((fx + p * nx, fy + p * ny, fz + p * nz), axis=-1)
        if not_ok.any():
            point[not_ok] = _NAN
            normal[not_ok] = _NAN
            tangential[not_ok] = _NAN
            tangential[none] = 0.0
        p = np.where(ok, p, np.where(none, 0.0, _NAN))
        tau = np.where(ok, tau, np.where(none, 0.0, _NAN))
        res = np.where(ok, res, _NAN)
    return BatchContacts(status=status, point=point, normal=normal, normal_force=p,
                         tangential_force=tangential, torsion=tau, residual=res)
