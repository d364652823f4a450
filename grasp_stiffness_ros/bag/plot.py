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
``index.png`` at any recording length: per-pixel-column min/max envelopes, alert bands, legend.

A plot of every sample of a one-hour, 1 kHz recording is a solid smear and slow to draw; what a
reader can see at ``W`` pixel columns is, per column, the range of the signal. So:

* :func:`envelope` decimates ``N`` samples to ``W`` columns of equal time width, keeping the min
  and the max of each column (vectorised: a sort check, ``searchsorted`` for the column edges and
  ``fmin/fmax.reduceat``; NaN samples are ignored, a column without a finite sample is NaN and
  draws as a gap). 10 M samples take well under a second.
* :class:`Envelope` builds the same thing chunk by chunk (a streaming ``analyze``): a fixed
  number of bins whose width doubles (adjacent pairs merged) whenever a chunk runs past the
  span covered so far, so its memory is ``O(bins)`` whatever the recording's length and its
  result equals :func:`envelope` over the same bin edges.
* :func:`intervals_from_events` turns summary.json-style alert events (``raised``/``cleared``
  pairs per ``(kind, finger)``) into intervals; one still open at the end closes at the last
  stamp.
* :func:`plot_index` draws the index envelope with the stability threshold, the fingers' normal
  force envelope in a panel below, the alert intervals as shaded bands with one colour per alert
  kind and a legend (no per-event labels), on a time axis in s, min or h as fits the duration.
  It takes plain (already decimated or raw) arrays, so a streaming writer can feed it
  :meth:`Envelope.result` arrays. It uses matplotlib's object API (no pyplot state), so it can
  run in threads (Dask workers).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, NamedTuple, Sequence

import numpy as np

from ..core.conventions import ALERT_KINDS, NS_PER_S

#: Pixel columns of the envelopes drawn (about the plot area's width in pixels at 100 dpi).
PLOT_COLUMNS = 1000
#: One fixed colour per alert kind (so the same kind looks the same in every index.png).
KIND_COLOURS = {
    'unstable': '#f2c14e', 'not_positive_definite': '#d62728', 'slip_risk': '#ff7f0e',
    'contact_lost': '#8c564b', 'stale': '#9467bd', 'bad_input': '#17becf',
    'sign_inverted': '#e377c2', 'hertz_validity': '#7f7f7f',
}


class EnvelopeArrays(NamedTuple):
    """A decimated series: column start times and the min / max of each column."""

    t_ns: np.ndarray  # (W,) int64, start of each column [ns]
    lo: np.ndarray  # (W,) or (W, k) float, min of the column (NaN: no finite sample)
    hi: np.ndarray  # same shape, max of the column


class Interval(NamedTuple):
    """An alert active from ``start_ns`` to ``end_ns`` (``finger`` '' for a grasp alert)."""

    kind: str
    finger: str
    start_ns: int
    end_ns: int


def _reduce_sorted(bins: np.ndarray, y: np.ndarray,
                   n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the per-bin NaN-ignoring min and max of ``y`` (N, ...), ``bins`` (N,) sorted."""
    lo = np.full((n_bins,) + y.shape[1:], np.nan)
    hi = lo.copy()
    if not len(y):
        return lo, hi
    first = np.searchsorted(bins, np.arange(n_bins))
    nonempty = first < np.r_[first[1:], len(bins)]
    starts = first[nonempty]
    with np.errstate(invalid='ignore'):
        lo[nonempty] = np.fmin.reduceat(y, starts, axis=0)
        hi[nonempty] = np.fmax.reduceat(y, starts, axis=0)
    return lo, hi


def _reduce_any(bins: np.ndarray, y: np.ndarray, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Return what :func:`_reduce_sorted` does, for bins in any order."""
    if len(bins) < 2 or bool(np.all(bins[1:] >= bins[:-1])):
        return _reduce_sorted(bins, y, n_bins)
    order = np.argsort(bins, kind='stable')
    return _reduce_sorted(bins[order], y[order], n_bins)


def envelope(t_ns: np.ndarray, y: np.ndarray, columns: int, *, t0_ns: int | None = None,
             width_ns: int | None = None) -> EnvelopeArrays:
    """
    Return the min/max envelope of ``y(t)`` over ``columns`` columns of equal time width.

    Parameters
    ----------
    t_ns : (N,) int
        Sample times [ns], any order (sorted input takes the fast path).
    y : (N,) or (N, k) float
        Values; NaN ignored.
    columns : int
        Number of columns ``W``.
    t0_ns, width_ns : int, optional
        Start of the first column and the column width [ns]; default ``t_ns.min()`` and
        ``ceil((t_ns.max() - t0 + 1) / W)``. Samples before ``t0`` go to the first column,
        past the last column to the last.

    Returns
    -------
    EnvelopeArrays
        ``t_ns = t0 + i * width`` and per-column min / max (NaN for a column without finite
        samples).

    """
    t = np.asarray(t_ns, np.int64)
    y = np.asarray(y, float)
    if columns < 1:
        raise ValueError(f'columns must be >= 1, got {columns}')
    if t0_ns is None:
        t0_ns = int(t.min()) if len(t) else 0
    if width_ns is None:
        span = int(t.max()) - t0_ns + 1 if len(t) else 1
        width_ns = max(1, -(-span // columns))
    bins = np.clip((t - t0_ns) // width_ns, 0, columns - 1)
    lo, hi = _reduce_any(bins, y, columns)
    return EnvelopeArrays(t0_ns + width_ns * np.arange(columns, dtype=np.int64), lo, hi)


class Envelope:
    """
    Incremental min/max envelope in bounded memory (for a streaming ``analyze``).

    ``bins`` (even) bins of equal width from the first stamp seen; when a chunk reaches past the
    last bin the width doubles (bins ``2i`` and ``2i + 1`` merge into ``i``) as often as needed, so
    memory stays ``O(bins * k)`` and :meth:`result` equals :func:`envelope` with
    ``t0_ns = first stamp`` and ``width_ns = final width`` over every sample added. With
    ``span_ns`` known in advance the width is fixed from the start (no re-binning). Stamps
    before the first one go to the first bin.
    """

    def __init__(self, bins: int = 2 * PLOT_COLUMNS, *, span_ns: int | None = None) -> None:
        if bins < 2 or bins % 2:
            raise ValueError(f'bins must be even and >= 2 (pairs merge), got {bins}')
        self.bins = int(bins)
        self.span_ns = span_ns
        self.t0_ns: int | None = None
        self.width_ns = max(1, -(-int(span_ns + 1) // self.bins)) if span_ns else 1
        self.lo: np.ndarray | None = None
        self.hi: np.ndarray | None = None
        self.count = 0

    def _double(self) -> None:
        """Merge adjacent bin pairs: the width doubles, the covered span too."""
        for name in ('lo', 'hi'):
            a = getattr(self, name)
            pairs = a.reshape((self.bins // 2, 2) + a.shape[1:])
            merge = np.fmin if name == 'lo' else np.fmax
            half = merge(pairs[:, 0], pairs[:, 1])
            rest = np.full((self.bins - len(half),) + a.shape[1:], np.nan)
            setattr(self, name, np.concatenate([half, rest]))
        self.width_ns *= 2

    def add(self, t_ns: np.ndarray, y: np.ndarray) -> None:
        """Add a chunk of samples ``t_ns`` (n,) [ns] and values ``y`` (n,) or (n, k)."""
        t = np.asarray(t_ns, np.int64)
        y = np.asarray(y, float)
        if not len(t):
            return
        if self.t0_ns is None:
            self.t0_ns = int(t[0])
            self.lo = np.full((self.bins,) + y.shape[1:], np.nan)
            self.hi = self.lo.copy()
        last = int(t.max()) - self.t0_ns
        while last >= self.width_ns * self.bins:
            self._double()
        bins = np.clip((t - self.t0_ns) // self.width_ns, 0, self.bins - 1)
        lo, hi = _reduce_any(bins, y, self.bins)
        with np.errstate(invalid='ignore'):
            self.lo = np.fmin(self.lo, lo)
            self.hi = np.fmax(self.hi, hi)
        self.count += len(t)

    def result(self) -> EnvelopeArrays:
        """Return the envelope so far (empty arrays before the first sample)."""
        if self.t0_ns is None:
            empty = np.zeros(0)
            return EnvelopeArrays(np.zeros(0, np.int64), empty, empty)
        t = self.t0_ns + self.width_ns * np.arange(self.bins, dtype=np.int64)
        return EnvelopeArrays(t, self.lo.copy(), self.hi.copy())


def intervals_from_events(events: Iterable[dict[str, Any]], last_ns: int) -> list[Interval]:
    """
    Return the alert intervals of summary.json-style events, ordered by start.

    ``events`` are dicts with ``stamp_ns``, ``kind``, ``finger`` and ``event`` (``'raised'`` or
    ``'cleared'``) in time order (:func:`bag.analyze.alert_events`). A raise opens the interval
    of its ``(kind, finger)``, the next clear of the same pair closes it; a second raise of an
    open pair and a clear of a closed one are ignored; an interval still open at the end closes
    at ``last_ns``.
    """
    open_at: dict[tuple[str, str], int] = {}
    out: list[Interval] = []
    for ev in events:
        key = (ev['kind'], ev['finger'])
        if ev['event'] == 'raised':
            open_at.setdefault(key, int(ev['stamp_ns']))
        elif ev['event'] == 'cleared' and key in open_at:
            out.append(Interval(*key, open_at.pop(key), int(ev['stamp_ns'])))
    for key, start in open_at.items():
        out.append(Interval(*key, start, max(start, int(last_ns))))
    out.sort(key=lambda iv: (iv.start_ns, iv.kind, iv.finger))
    return out


def time_unit(duration_s: float) -> tuple[str, float]:
    """Return the time axis unit for a duration and seconds per unit: s, min or h."""
    if duration_s < 180:
        return 's', 1.0
    if duration_s < 3 * 3600:
        return 'min', 60.0
    return 'h', 3600.0


def _merged_spans(spans: Sequence[tuple[float, float]], min_width: float) -> np.ndarray:
    """Return the spans widened to ``min_width`` (one pixel) and merged where they overlap."""
    a = np.array(sorted(spans), float).reshape(-1, 2)
    short = a[:, 1] - a[:, 0] < min_width
    a[short, 1] = a[short, 0] + min_width
    merged: list[list[float]] = []
    for s, e in a.tolist():
        if merged and s <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], e)
        else:
            merged.append([s, e])
    return np.array(merged).reshape(-1, 2)


def _band(ax: Any, x: np.ndarray, lo: np.ndarray, hi: np.ndarray, colour: Any,
          label: str | None, lw: float) -> None:
    """Draw one envelope: the min..max band filled, its edges drawn (a line where lo == hi)."""
    ax.fill_between(x, lo, hi, color=colour, alpha=0.35, lw=0)
    ax.plot(x, hi, color=colour, lw=lw, label=label)
    ax.plot(x, lo, color=colour, lw=lw)


def plot_index(path: str | Path, index: EnvelopeArrays, force: EnvelopeArrays,
               intervals: Sequence[Interval], *, fingers: Sequence[str],
               threshold: float | None = None, min_contact_force: float | None = None,
               index_label: str = 'stability index', first_ns: int | None = None,
               last_ns: int | None = None, title: str = 'grasp-stiffness analyze') -> None:
    """
    Write index.png: index envelope over threshold and alert bands, normal forces below.

    Parameters
    ----------
    path : str or Path
        The PNG written.
    index : EnvelopeArrays
        Index envelope, ``lo``/``hi`` of shape (W,) (raw samples: ``lo = hi = values``).
    force : EnvelopeArrays
        Normal force envelope [N], ``lo``/``hi`` of shape (W, F), one column per finger.
    intervals : sequence of Interval
        Alert intervals (:func:`intervals_from_events`).
    fingers : sequence of str
        Finger names, in the columns' order.
    threshold, min_contact_force : float, optional
        ``stability_threshold`` (index units) and ``min_contact_force`` [N], drawn as lines.
    index_label : str
        Legend label of the index.
    first_ns, last_ns : int, optional
        Stamps of the first and last sample (time zero and the axis end); default the
        envelope's first column and last column start.
    title : str
        Figure title.

    """
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    t_idx = np.asarray(index.t_ns, np.int64)
    first = int(first_ns if first_ns is not None else (t_idx[0] if len(t_idx) else 0))
    last = int(last_ns if last_ns is not None else (t_idx[-1] if len(t_idx) else first))
    duration = max(0.0, (last - first) / NS_PER_S)
    unit, per = time_unit(duration)
    scale = 1.0 / (NS_PER_S * per)
    by_kind: dict[str, list[Interval]] = {}
    for iv in intervals:
        by_kind.setdefault(iv.kind, []).append(iv)
    order = [k for k in ALERT_KINDS if k in by_kind] + sorted(set(by_kind) - set(ALERT_KINDS))

    # Index over the alerts' lanes (one row per kind present) over the normal forces.
    fig = Figure(figsize=(11, 6.5), dpi=100)
    lanes_h = 0.22 * max(1, len(order))
    ax1, lanes, ax2 = fig.subplots(3, 1, sharex=True,
                                   gridspec_kw={'height_ratios': (3, lanes_h, 2)})

    def x(t: np.ndarray) -> np.ndarray:
        half = int(np.median(np.diff(t))) // 2 if len(t) > 1 else 0  # column centres
        return (t + half - first) * scale

    if len(t_idx):
        _band(ax1, x(t_idx), index.lo, index.hi, 'tab:blue', index_label, 0.8)
    if threshold is not None:
        ax1.axhline(threshold, color='black', ls='--', lw=0.9,
                    label=f'stability_threshold = {threshold:g}')
    t_f = np.asarray(force.t_ns, np.int64)
    columns = max(1, len(fingers))   # (0, F) when there is no sample: an empty plot
    lo_f = np.asarray(force.lo, float).reshape(len(t_f), -1 if len(t_f) else columns)
    hi_f = np.asarray(force.hi, float).reshape(len(t_f), -1 if len(t_f) else columns)
    colours = ['tab:blue', 'tab:green', 'tab:purple', 'black', 'tab:cyan', 'tab:pink']
    for j, name in enumerate(fingers):
        if j < lo_f.shape[1] and len(t_f):
            _band(ax2, x(t_f), lo_f[:, j], hi_f[:, j],
                  colours[j % len(colours)], f'{name} P', 0.7)
    if min_contact_force is not None:
        ax2.axhline(min_contact_force, color='grey', ls=':', lw=0.9,
                    label=f'min_contact_force = {min_contact_force:g} N')

    # Alert bands: one colour per kind (all fingers of that kind together), at least a pixel
    # column wide so that a short alert in an hour-long plot still shows; shaded across the
    # index panel and as a bar in the kind's lane.
    min_width = max(duration / per, 1e-12) / PLOT_COLUMNS
    handles = []
    for row, kind in enumerate(order):
        ivs = by_kind[kind]
        spans = _merged_spans([((iv.start_ns - first) * scale, (iv.end_ns - first) * scale)
                               for iv in ivs], min_width)
        colour = KIND_COLOURS.get(kind, 'tab:gray')
        # One collection per kind and panel (axvspan per interval is slow for thousands).
        verts = [((s, 0.0), (s, 1.0), (e, 1.0), (e, 0.0)) for s, e in spans.tolist()]
        ax1.add_collection(PolyCollection(verts, transform=ax1.get_xaxis_transform(),
                                          facecolors=colour, alpha=0.3, lw=0, zorder=0.5),
                           autolim=False)
        y0, y1 = row + 0.1, row + 0.9
        lanes.add_collection(PolyCollection(
            [((s, y0), (s, y1), (e, y1), (e, y0)) for s, e in spans.tolist()],
            facecolors=colour, lw=0), autolim=False)
        who = sorted({iv.finger for iv in ivs if iv.finger})
        label = f"{kind} ({', '.join(who)})" if who else kind
        handles.append(Patch(color=colour, alpha=0.6, label=f'{label}: {len(ivs)}x'))
    lanes.set_ylim(len(order) or 1, 0)
    lanes.set_yticks([k + 0.5 for k in range(len(order))], order, fontsize=7)
    lanes.tick_params(axis='y', length=0)
    if not order:
        lanes.text(0.5, 0.5, 'no alerts', transform=lanes.transAxes, ha='center',
                   va='center', fontsize=8, color='grey')

    ax1.set_ylabel('stability index')
    lines, labels = ax1.get_legend_handles_labels()
    if handles:
        heading = Patch(color='none', label='alerts (shaded), raised:')
        lines = lines + [heading] + handles
        labels = labels + [h.get_label() for h in [heading] + handles]
    ax1.legend(lines, labels, loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8,
               frameon=False)
    ax2.set_ylabel('normal force P [N]')
    ax2.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax2.set_xlabel(f'time from first sample [{unit}]')
    ax2.set_xlim(0.0, max(duration / per, 1e-9))
    ax1.set_title(title, fontsize=10)
    ax1.grid(True, lw=0.3, alpha=0.5)
    ax2.grid(True, lw=0.3, alpha=0.5)
    lanes.grid(True, axis='x', lw=0.3, alpha=0.5)
    fig.subplots_adjust(left=0.12, right=0.79, top=0.95, bottom=0.08, hspace=0.06)
    fig.savefig(path)


def plot_index_samples(path: str | Path, stamps_ns: np.ndarray, index: np.ndarray,
                       normal_force: np.ndarray, events: Iterable[dict[str, Any]], *,
                       fingers: Sequence[str], columns: int = PLOT_COLUMNS,
                       **kwargs: Any) -> None:
    """
    Write index.png from whole-recording arrays: decimate them, then :func:`plot_index`.

    ``stamps_ns`` (N,) [ns], ``index`` (N,), ``normal_force`` (N, F) [N], ``events``
    summary.json-style alert events; ``kwargs`` go to :func:`plot_index`.
    """
    t = np.asarray(stamps_ns, np.int64)
    if len(t):
        first, last = int(t.min()), int(t.max())
        idx = envelope(t, index, columns)
        force = envelope(t, np.asarray(normal_force, float).reshape(len(t), -1), columns)
    else:
        first = last = 0
        idx = force = EnvelopeArrays(np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 1)))
    plot_index(path, idx, force, intervals_from_events(events, last), fingers=fingers,
               first_ns=first, last_ns=last, **kwargs)
