"""The DNF's internals over a run: ‖Ŵ‖, p, h and the torque split (docs/src/theory.md §3–§6).

A Result of the DNF controller records ``diagnostics`` per step: ``W_norm`` (‖Ŵ‖_F),
``W_norm_joints`` (row norms ‖Ŵ_l‖, with ``diagnostics="full"``), ``p``, ``h`` and the
split u = u_Ic + u_Ia + u_p + u_n (u_I = u_Ic + u_Ia; older results: ``u_I``, ``u_p``,
``u_n``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from nfdi.errors import ConfigError, ShapeError
from nfdi.viz import style
from nfdi.viz.runs import as_runs, check_runs, joint_names, resolve_window, run_title

if TYPE_CHECKING:  # annotations only
    from nfdi.sim.result import Result

__all__ = ["DIAGNOSTIC_PANELS", "diagnostics_figure"]

#: Diagnostics panels: (key, axis label), in the order drawn.
DIAGNOSTIC_PANELS: tuple[tuple[str, str], ...] = (
    ("W_norm", r"$\|\hat{W}\|_F$"),
    ("W_norm_joints", r"$\|\hat{W}_l\|$ (row $l$)"),
    ("p", "$p$"),
    ("h", "$h$"),
)
#: the torque split u = u_Ic + u_Ia + u_p + u_n, with the label and line style of each term
_SPLIT = {"u_Ic": (r"$u_{I,c}$", "#1f77b4", "-"), "u_Ia": (r"$u_{I,a}$", "#2ca02c", "--"),
          "u_I": (r"$u_I$", "#1f77b4", "-"), "u_p": (r"$u_p$", "#ff7f0e", "-."),
          "u_n": (r"$u_n$", "#9467bd", ":")}
_SPLIT_KEYS = ("u_Ic", "u_Ia", "u_p", "u_n")
_SPLIT_KEYS_OLD = ("u_I", "u_p", "u_n")
#: one colour per joint (the per-joint ‖Ŵ_l‖ panel)
_JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                 "#7f7f7f", "#bcbd22", "#17becf")


def _split_keys(diags: dict[str, Any]) -> list[str]:
    split = [k for k in _SPLIT_KEYS if k in diags]
    if not {"u_Ic", "u_Ia"} & set(split):  # results without the split of u_I
        split = [k for k in _SPLIT_KEYS_OLD if k in diags]
    return split


def diagnostics_figure(result: Result, window: str = "auto", *, title: str | None = None) -> Figure:
    """DNF internals over time: ‖Ŵ‖ (per joint), p, h and, per joint, the torque split.

    Panels are drawn for the keys present in ``result.diagnostics`` (see the module
    docstring), one axis each, then one axis per joint overlaying the split terms. One
    legend, right of the axes, names the split terms and the joints.

    Raises:
        ConfigError: none of those keys is present (e.g. a baseline controller's run), or
            more than one Result is given.
    """
    runs = as_runs(result)
    if len(runs) != 1:
        raise ConfigError("diagnostics_figure draws one Result; got "
                          f"{len(runs)} ({', '.join(runs)})")
    label, r = next(iter(runs.items()))
    n = check_runs(runs)
    diags = dict(getattr(r, "diagnostics", {}) or {})
    panels = [(k, lab) for k, lab in DIAGNOSTIC_PANELS if k in diags]
    split = _split_keys(diags)
    if not panels and not split:
        raise ConfigError(f"result '{label}' has none of the DNF diagnostics "
                          + ", ".join([k for k, _ in DIAGNOSTIC_PANELS] + list(_SPLIT_KEYS))
                          + f"; it has: {', '.join(diags) or 'none'}")
    names = joint_names(runs, n)
    win = resolve_window(window, runs)
    rows = len(panels) + (n if split else 0)
    fig = Figure(figsize=(8.0, 1.6 * rows + 1.0), layout="constrained")
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0].tolist()
    fig.suptitle(title or run_title(runs, "DNF diagnostics", win))
    t = np.asarray(r.t, dtype=float)[:-1]
    mask = win.mask(t)
    for ax, (key, lab) in zip(axes, panels, strict=False):
        _panel(ax, t[mask], np.asarray(diags[key], dtype=float).reshape(len(t), -1)[mask],
               names if np.size(diags[key]) == len(t) * n and n > 1 else None)
        ax.set_ylabel(lab)
    for j, ax in enumerate(axes[len(panels):] if split else []):
        _split_panel(ax, t, mask, diags, split, j, n, names[j])
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_xlim(win.start, win.end)
    axes[-1].set_xlabel("t [s]")
    style.legend_outside(fig, axes)
    return fig


def _panel(ax: Any, t: np.ndarray, v: np.ndarray, joints: list[str] | None) -> None:
    for c in range(v.shape[1]):
        ax.plot(t, v[:, c], color=_JOINT_COLORS[c % len(_JOINT_COLORS)], linewidth=1.1,
                label=joints[c] if joints is not None else None)


def _split_panel(ax: Any, t: np.ndarray, mask: np.ndarray, diags: dict[str, Any],
                 split: list[str], j: int, n: int, name: str) -> None:
    """Joint j's split terms, y-limited to their 0.2–99.8 % percentiles when a few samples
    (the initial transient) would otherwise flatten the rest."""
    values = []
    for key in split:
        v = np.asarray(diags[key], dtype=float).reshape(len(t), -1)
        if v.shape[1] != n:
            raise ShapeError(f"diagnostics[{key!r}] has shape {np.shape(diags[key])}; "
                             f"expected ({len(t)}, {n})")
        text, color, linestyle = _SPLIT[key]
        ax.plot(t[mask], v[mask, j], label=text, color=color, linestyle=linestyle,
                linewidth=1.2)
        values.append(v[mask, j])
    ax.set_ylabel(f"$u_{{{j + 1}}}$ split [N·m]\n{name}")
    if _robust_ylim(ax, np.concatenate(values)):
        ax.text(0.995, 0.96, "y: 0.2–99.8 % of samples", transform=ax.transAxes, ha="right",
                va="top", fontsize="x-small", color="0.35")


def _robust_ylim(ax: Any, values: np.ndarray) -> bool:
    """Limit the y-axis to the 0.2–99.8 % percentiles when that range is under half the
    full one; returns whether it did."""
    values = values[np.isfinite(values)]
    if values.size < 20:
        return False
    lo, hi = np.percentile(values, [0.2, 99.8])
    full = float(values.max() - values.min())
    if full <= 0 or (hi - lo) > 0.5 * full:
        return False
    pad = 0.1 * (hi - lo) or 1.0
    ax.set_ylim(lo - pad, hi + pad)
    return True
