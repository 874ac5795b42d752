"""Figures of closed-loop runs: tracking errors (the paper's Figs. 1–4), positions, torques.

Every function takes one Result or a ``{label: Result}`` mapping (curves overlaid, in the
mapping's order, each in its controller's style, :mod:`nfdi.viz.style`) and returns a
``matplotlib.figure.Figure`` with one axis per joint. Nothing is shown; call
:func:`save_figure` to write PNG and PDF. Figures are built with ``matplotlib.figure.Figure``
directly (no pyplot state), so any backend, including Agg, works.

What every figure says (:mod:`nfdi.viz.runs`): the title names the arm, the controllers and
δ; the window follows the run's length (``"auto"``: the whole planned run); a diverged run
is drawn until it diverged and marked on the axes ("diverged at t = …", a dotted line in its
colour) and in the legend; legends sit right of the axes. A Result needs ``t`` (K+1,), ``q``
and ``q_d`` (K+1, n); torque figures ``u`` (K, n); ``meta["joint_names"]`` labels the axes,
``meta["scenario"]["disturbances"]`` shades the disturbance windows.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from nfdi.errors import ConfigError, ShapeError
from nfdi.viz import style
from nfdi.viz.runs import (
    WINDOWS,
    Window,
    as_runs,
    check_runs,
    controller_name,
    disturbance_spans,
    divergence,
    effort_limits,
    joint_names,
    resolve_window,
    run_title,
)

if TYPE_CHECKING:  # annotations only
    from nfdi.sim.result import Result

__all__ = [
    "WINDOWS",
    "comparison_figure",
    "paper_figure",
    "save_figure",
    "torque_figure",
]

#: Seconds before the first disturbance where the zoom column starts.
ZOOM_LEAD = 5.0


def _figure(rows: int, title: str, *, width: float = 8.0, columns: int = 1
            ) -> tuple[Figure, list, list]:
    """A figure of ``rows`` axes (shared time) and, with ``columns=2``, as many zoom axes."""
    fig = Figure(figsize=(width if columns == 1 else 12.0, 1.7 * rows + 1.0),
                 layout="constrained")
    grid = fig.add_gridspec(rows, columns)
    main = [fig.add_subplot(grid[0, 0])]
    main += [fig.add_subplot(grid[j, 0], sharex=main[0]) for j in range(1, rows)]
    zooms: list = []
    if columns == 2:
        zooms = [fig.add_subplot(grid[0, 1])]
        zooms += [fig.add_subplot(grid[j, 1], sharex=zooms[0]) for j in range(1, rows)]
    for ax in main + zooms:
        ax.grid(True, alpha=0.3)
        if ax not in (main[-1], zooms[-1] if zooms else None):
            ax.tick_params(labelbottom=False)
    fig.suptitle(title)
    return fig, main, zooms


def _styles(runs: dict[str, Any]) -> list[style.LineStyle]:
    return style.styles_for(list(runs), [controller_name(r) for r in runs.values()])


def _label(label: str, result: Any) -> str:
    div = divergence(result)
    return label if div is None else f"{label} (diverged at t = {div[0]:.3g} s)"


def _finite_rows(t: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keep = np.all(np.isfinite(values), axis=1)
    return t[keep], values[keep]


def _mark_divergence(axes: list, runs: dict[str, Any], styles: list[style.LineStyle],
                     window: Window) -> None:
    """A dotted line at each diverged run's last instant on every axis, and on the top axis
    "<label> diverged at t = …", in the run's colour."""
    row = 0
    for (label, r), st in zip(runs.items(), styles, strict=True):
        div = divergence(r)
        if div is None or not window.start - 1e-9 <= div[0] <= window.end + 1e-9:
            continue
        for ax in axes:
            ax.axvline(div[0], color=st.color, linestyle=":", linewidth=1.2, zorder=5)
        early = div[0] < 0.6 * window.end + 0.4 * window.start
        note = axes[0].annotate(
            f"{label} diverged at t = {div[0]:.3g} s", xy=(div[0], 1.0),
            xycoords=("data", "axes fraction"), xytext=(6 if early else -6, -4 - 14 * row),
            textcoords="offset points", va="top", ha="left" if early else "right",
            fontsize="small", color=st.color, zorder=6,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": st.color, "alpha": 0.9})
        note.set_in_layout(False)
        row += 1


def _title(given: str | None, runs: dict[str, Any], what: str, window: Window) -> str:
    """The given title, or :func:`run_title`; a single diverged run adds why it diverged."""
    if given:
        return given
    text = run_title(runs, what, window)
    div = divergence(next(iter(runs.values()))) if len(runs) == 1 else None
    if div is not None and div[1]:
        text += "\n" + textwrap.fill(f"diverged at t = {div[0]:.3g} s: {div[1]}", 90)
    return text


def _plot(ax: Any, t: np.ndarray, y: np.ndarray, st: style.LineStyle, **kw: Any) -> None:
    """A curve in its style; a curve of a few samples (a run that diverged at once) also
    shows its samples as dots."""
    extra = {"marker": "o", "markersize": 3} if t.size < 12 else {}
    ax.plot(t, y, **st.kwargs(), **extra, **kw)


def _shade(axes: list, spans: list[tuple[float, float]]) -> None:
    for j, ax in enumerate(axes):
        for i, (a, b) in enumerate(spans):
            ax.axvspan(a, b, color=style.DISTURBANCE, zorder=0,
                       label="disturbance" if i == 0 and j == 0 else None)


def _zoom_start(window: Window, spans: list[tuple[float, float]]) -> float:
    """Where the zoom column starts: ``ZOOM_LEAD`` s before the first disturbance inside the
    window, else 10 s into a window of ≥ 20 s, else half-way."""
    inside = [a for a, _ in spans if window.start < a < window.end]
    if inside:
        return max(window.start, inside[0] - ZOOM_LEAD)
    length = window.end - window.start
    return window.start + (10.0 if length >= 20.0 else 0.5 * length)


def _zoomable(curves: list, t_zoom: float) -> bool:
    return any(int(np.count_nonzero(t >= t_zoom)) >= 2 for t, _, _ in curves)


def paper_figure(
    results: Result | Mapping[str, Result],
    window: str = "auto",
    *,
    title: str | None = None,
    degrees: bool = False,
    zoom: bool | None = None,
    duration: float | None = None,
) -> Figure:
    """Tracking errors e_l = q_l − q_d,l per joint, as in the paper's Figs. 1–4.

    Disturbance windows of the first run's scenario are shaded. The zoom column (right) shows
    each joint from t_z to the window's end on its own y-scale — t_z 5 s before the first
    disturbance, else 10 s into a window of at least 20 s, else the window's second half —
    so that the small steady-state error stays visible beside a large initial one; it is
    drawn only when some run has samples there. When some runs diverged and others did not,
    the y-limits (and the zoom) come from those that did not.

    Args:
        results: a Result or ``{label: Result}`` (e.g. ``{"DNF": r1, "DNN": r2}``) overlaid.
        window: ``"auto"``/``"all"`` (the whole run), ``"first40"`` (t ≤ 40 s) or
            ``"last10"`` (the last 10 s).
        title: figure title (default: arm, controllers, δ, "tracking errors" and the window).
        degrees: plot errors in degrees instead of radians.
        zoom: draw the zoom column (default: for ``auto``, ``all`` and ``first40``, when
            not empty).
        duration: the planned run length T (s) (default: the runs' planned duration from
            their scenario, which a diverged run did not reach).

    Returns:
        A Figure with one axis per joint (``fig.axes[:n]``), one line per result, then the n
        zoom axes (``fig.axes[n:2n]``) when zoomed.
    """
    runs = as_runs(results)
    n = check_runs(runs)
    win = resolve_window(window, runs, duration)
    names = joint_names(runs, n)
    styles = _styles(runs)
    scale, unit = (180.0 / np.pi, "deg") if degrees else (1.0, "rad")
    curves, kept = [], []
    for (label, r), st in zip(runs.items(), styles, strict=True):
        t = np.asarray(r.t, dtype=float)
        mask = win.mask(t)
        e = (np.asarray(r.q, dtype=float) - np.asarray(r.q_d, dtype=float))[mask] * scale
        curve = (*_finite_rows(t[mask], e), st)
        curves.append((_label(label, r), *curve))
        if divergence(r) is None:
            kept.append(curve)
    spans = disturbance_spans(next(iter(runs.values())))
    t_zoom = _zoom_start(win, spans)
    zoomed = (win.name != "last10" if zoom is None else zoom) and \
        _zoomable([c[1:] for c in curves], t_zoom) and t_zoom > win.start
    fig, axes, zooms = _figure(n, _title(title, runs, "tracking errors", win),
                               columns=2 if zoomed else 1)
    for label, t, e, st in curves:
        for j, ax in enumerate(axes):
            _plot(ax, t, e[:, j], st, label=label)
    for j, ax in enumerate(axes):
        ax.set_ylabel(style.error_label(j + 1, unit, names[j]))
        ax.axhline(0.0, **style.ZERO.kwargs())
        _fit_y(ax, [e[:, j] for _, e, _ in (kept or [c[1:] for c in curves])])
    axes[0].set_xlim(win.start, win.end)
    _shade(axes, [(a, b) for a, b in spans if b > win.start and a < win.end])
    _mark_divergence(axes, runs, styles, win)
    axes[-1].set_xlabel("t [s]")
    if zoomed:
        _draw_zoom(zooms, [c[1:] for c in curves] if not kept else kept, t_zoom, win, spans,
                   unit, names)
    style.legend_outside(fig, axes)
    return fig


def _fit_y(ax: Any, values: list[np.ndarray], pad: float = 0.06) -> None:
    data = [v for v in values if v.size]
    if not data:
        return
    lo = min(float(v.min()) for v in data)
    hi = max(float(v.max()) for v in data)
    margin = pad * (hi - lo) or 1e-6
    ax.set_ylim(lo - margin, hi + margin)


def _draw_zoom(zooms: list, curves: list, t_zoom: float, win: Window,
               spans: list[tuple[float, float]], unit: str, names: list[str]) -> None:
    """Each joint's error from t_zoom to the window's end, on its own y-scale."""
    for j, ax in enumerate(zooms):
        parts = [(t[t >= t_zoom], e[t >= t_zoom, j], st) for t, e, st in curves]
        for t, e, st in parts:
            ax.plot(t, e, **st.kwargs())
        ax.axhline(0.0, **style.ZERO.kwargs())
        _fit_y(ax, [e for _, e, _ in parts], pad=0.08)
        ax.set_ylabel(style.error_label(j + 1, unit), fontsize="small")
    zooms[0].set_xlim(t_zoom, win.end)
    _shade(zooms, [(a, b) for a, b in spans if b > t_zoom])
    zooms[0].set_title(f"zoom: t ≥ {t_zoom:g} s, own y-scale per joint", fontsize="small")
    zooms[-1].set_xlabel("t [s]")


def torque_figure(results: Result | Mapping[str, Result], window: str = "auto", *,
                  title: str | None = None, limits: float | Sequence[float] | None = None,
                  duration: float | None = None) -> Figure:
    """Applied torques u_l (commanded, after saturation) per joint, with the effort limits.

    The limits ±τ̄_l are dashed lines: ``limits`` (a number or (n,)) when given, else the
    scenario's ``effort_limit``, else the plant's URDF efforts (the plant rebuilt from the
    first run's ``meta``); the legend says whether the run clipped at them.

    Args:
        results: a Result or ``{label: Result}``; each needs ``u`` (K, n).
        window: ``"auto"``/``"all"``, ``"first40"`` or ``"last10"``.
        title: figure title (default: arm, controllers, δ, "joint torques", the window).
        limits: effort limits to draw (N·m).
        duration: the planned run length T (s) (default: from the runs' scenario).
    """
    runs = as_runs(results)
    n = check_runs(runs)
    for label, r in runs.items():
        if np.asarray(r.u).shape != (np.asarray(r.t).shape[0] - 1, n):
            raise ShapeError(f"result '{label}': u has shape {np.asarray(r.u).shape}; expected "
                             f"({np.asarray(r.t).shape[0] - 1}, {n})")
    win = resolve_window(window, runs, duration)
    names = joint_names(runs, n)
    styles = _styles(runs)
    fig, axes, _ = _figure(n, _title(title, runs, "joint torques", win))
    for (label, r), st in zip(runs.items(), styles, strict=True):
        t = np.asarray(r.t, dtype=float)  # u(k) is held over [t_k, t_k+1): K + 1 edges
        u = np.asarray(r.u, dtype=float)
        held = np.vstack([u, u[-1:]]) if u.shape[0] else np.zeros((0, n))
        mask = win.mask(t[: held.shape[0]])
        t_u, u_held = _finite_rows(t[: held.shape[0]][mask], held[mask])
        extra = {"marker": "o", "markersize": 3} if t_u.size < 12 else {}
        for j, ax in enumerate(axes):
            ax.step(t_u, u_held[:, j], where="post", label=_label(label, r), **st.kwargs(),
                    **extra)
    _draw_limits(axes, *effort_limits(next(iter(runs.values())), limits))
    for j, ax in enumerate(axes):
        ax.set_ylabel(style.torque_label(j + 1, names[j]))
    axes[0].set_xlim(win.start, win.end)
    _mark_divergence(axes, runs, styles, win)
    axes[-1].set_xlabel("t [s]")
    style.legend_outside(fig, axes)
    return fig


def _draw_limits(axes: list, limits: np.ndarray | None, clipped: bool) -> None:
    """±limit per joint as dashed lines (none where the limit is infinite)."""
    if limits is None:
        return
    label = "effort limit" + ("" if clipped else " (not applied)")
    first = True
    for ax, lim in zip(axes, limits, strict=True):
        if not np.isfinite(lim):
            continue
        for sign in (1.0, -1.0):
            ax.axhline(sign * lim, label=label if first else None, **style.LIMIT.kwargs())
            first = False


def comparison_figure(results: Result | Mapping[str, Result], window: str = "auto", *,
                      title: str | None = None, duration: float | None = None) -> Figure:
    """Positions q_l of several runs overlaid on the desired q_d,l (from the first), per joint.

    Args:
        results: a Result or ``{label: Result}``.
        window: ``"auto"``/``"all"``, ``"first40"`` or ``"last10"``.
        title: figure title (default: arm, controllers, δ, "joint positions", the window).
        duration: the planned run length T (s) (default: from the runs' scenario).
    """
    runs = as_runs(results)
    n = check_runs(runs)
    win = resolve_window(window, runs, duration)
    names = joint_names(runs, n)
    styles = _styles(runs)
    fig, axes, _ = _figure(n, _title(title, runs, "joint positions", win))
    first = next(iter(runs.values()))
    t0 = np.asarray(first.t, dtype=float)
    m0 = win.mask(t0)
    qd = np.asarray(first.q_d, dtype=float)[m0]
    for j, ax in enumerate(axes):
        ax.plot(t0[m0], qd[:, j], label="desired $q_d$", alpha=0.35, **style.DESIRED.kwargs())
    for (label, r), st in zip(runs.items(), styles, strict=True):
        t = np.asarray(r.t, dtype=float)
        mask = win.mask(t)
        t_q, q = _finite_rows(t[mask], np.asarray(r.q, dtype=float)[mask])
        for j, ax in enumerate(axes):
            _plot(ax, t_q, q[:, j], st, label=_label(label, r))
    for j, ax in enumerate(axes):
        ax.set_ylabel(style.position_label(j + 1, names[j]))
    axes[0].set_xlim(win.start, win.end)
    _mark_divergence(axes, runs, styles, win)
    axes[-1].set_xlabel("t [s]")
    style.legend_outside(fig, axes)
    return fig


def save_figure(fig: Figure, stem: str | Path, *, formats: Sequence[str] = ("png", "pdf"),
                dpi: int = 150) -> tuple[Path, ...]:
    """Write ``fig`` as ``<stem>.png`` and ``<stem>.pdf`` (parent directories created).

    PNG files carry no timestamp (``Software`` only), so the same figure gives the same bytes.

    Returns:
        The paths written, in the order of ``formats``.
    """
    stem = Path(stem)
    allowed = ("png", "pdf", "svg")
    bad = [f for f in formats if f not in allowed]
    if bad:
        raise ConfigError(f"unsupported figure formats {bad}; choose from {', '.join(allowed)}")
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        metadata = {"CreationDate": None} if fmt == "pdf" else (
            {"Date": None} if fmt == "svg" else None)
        fig.savefig(path, format=fmt, dpi=dpi, metadata=metadata)
        paths.append(path)
    return tuple(paths)
