"""The figures of the suite's report.html, in the one figure style (:mod:`nfdi.viz.style`):
per scenario a Pareto figure (score against torque variation, one panel per arm), and per
arm × scenario the error and torque norms over time of each controller's median run.

Figures are PNGs embedded as base64 (``<img src="data:...">``); the DNF is bold and on top,
the others distinct and muted, the legend outside the axes; the torque panel's y range is
that of t ≥ :data:`TORQUE_FROM` s, so the start's spikes (clipped, said in the title) do not
flatten it.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Callable, Sequence
from typing import Any

from nfdi.bench.leaderboard import Cell, _ordered, _ordered_arms, _ordered_ctrls
from nfdi.bench.names import display_name

__all__ = ["TORQUE_FROM", "pareto_html", "time_figures_html"]

#: The torque panel's y range covers t ≥ this (s): the start's peaks are clipped.
TORQUE_FROM = 0.5
_DPI = 80


def _png(fig: Any) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _img(alt: str, png: str) -> str:
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{png}">'


def pareto_html(cells: Sequence[Cell], defaults: dict[str, float],
                anchor: Callable[[str], str]) -> str:
    """Per scenario: score against torque variation (log–log), a panel per arm; failed cells
    hollow, the DNF bold. Cells without a torque-variation figure are left out."""
    import matplotlib

    matplotlib.use("Agg")
    chosen = [c for c in cells if abs(c.delta - defaults.get(c.arm, c.delta)) < 1e-12
              and c.torque_variation is not None and c.score.mean is not None]
    parts = [f'<h2 id="{anchor("Pareto")}">Score against torque variation (Pareto)</h2>',
             "<p>Each point a controller's cell at the arm's default δ: x the torque total "
             "variation per second ÷ τ_max (worst joint, mean over runs), y the score; a "
             "hollow marker: some run failed (the score of the runs that completed). Lower "
             "left is better on both.</p>"]
    for scen in _ordered({c.scenario for c in chosen}):
        group = [c for c in chosen if c.scenario == scen]
        parts.append(f'<h3 id="{anchor("pareto " + scen)}">Pareto — {html.escape(scen)}</h3>')
        parts.append(_img(f"pareto {scen}", _pareto_png(group, scen)))
    return "\n".join(parts)


def _pareto_png(group: Sequence[Cell], scen: str) -> str:
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator, NullFormatter

    from nfdi.viz.style import legend_outside, styles_for

    arms = _ordered_arms({c.arm for c in group})
    ctrls = _ordered_ctrls({c.controller for c in group})
    styles = dict(zip(ctrls, styles_for([display_name(c) for c in ctrls]), strict=True))
    ncols = min(4, len(arms))
    nrows = -(-len(arms) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.0 * ncols + 2.4, 2.6 * nrows),
                             layout="constrained", squeeze=False)
    for ax, arm in zip(axes.flat, arms, strict=False):
        for c in (c for c in group if c.arm == arm):
            st = styles[c.controller]
            bold = st.linewidth > 1.5
            ax.scatter([c.torque_variation], [c.score.mean], s=70 if bold else 30,
                       marker="*" if bold else "o", zorder=st.zorder + 2,
                       facecolors="none" if c.failed else st.color, edgecolors=st.color,
                       linewidths=1.2, label=c.label())
        ax.set(xscale="log", yscale="log", title=arm)
        ax.xaxis.set_minor_formatter(NullFormatter())  # narrow decades: no crowded labels
        ax.xaxis.set_major_locator(LogLocator(numticks=4))
        ax.tick_params(labelsize="small")
    for ax in axes.flat[len(arms):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("score [rad]")
    for ax in axes[-1, :]:
        ax.set_xlabel("TV/s ÷ τ_max [1/s]")
    fig.suptitle(f"{scen}: score against torque variation")
    legend_outside(fig, axes.flat)
    return _png(fig)


def time_figures_html(runs_of: Sequence[tuple[str, str, list[tuple[Cell, dict[str, Any]]]]],
                      anchor: Callable[[str], str]) -> str:
    """Per (arm, scenario, [(cell, median run)]): error and torque norms over time."""
    import matplotlib

    matplotlib.use("Agg")
    parts = [f'<h2 id="{anchor("Over time")}">Error and torque over time (median run of '
             "each controller)</h2>"]
    for arm, scen, runs in runs_of:
        parts.append(f'<h3 id="{anchor(arm + " " + scen)}">{html.escape(arm)} — '
                     f"{html.escape(scen)}</h3>")
        parts.append(_img(f"{arm} {scen}", _time_png(runs, f"{arm} — {scen}")))
    return "\n".join(parts)


def _time_png(runs: list[tuple[Cell, dict[str, Any]]], title: str) -> str:
    import matplotlib.pyplot as plt
    import numpy as np

    from nfdi.viz.style import legend_outside, styles_for

    fig, (ax_e, ax_u) = plt.subplots(1, 2, figsize=(12, 3.6), layout="constrained")
    styles = styles_for([display_name(c.controller) for c, _ in runs])
    top = 0.0
    for (cell, rec), st in zip(runs, styles, strict=True):
        tr = rec["trace"]
        t, u = np.asarray(tr["t"]), np.asarray(tr["u_norm"])
        ax_e.semilogy(t, np.maximum(tr["e_norm"], 1e-9), label=cell.label(), **st.kwargs())
        ax_u.plot(t, u, **st.kwargs())
        late = u[t >= TORQUE_FROM]
        top = max(top, float(np.max(late)) if late.size else 0.0)
    ax_e.set(xlabel="$t$ [s]", ylabel=r"$\|e\|$ [rad]", title="tracking error")
    ax_u.set(xlabel="$t$ [s]", ylabel=r"$\|u\|$ [N·m]",
             title=f"torque (y range from t = {TORQUE_FROM:g} s; the start's peaks clipped)")
    if top > 0:
        ax_u.set_ylim(0, 1.1 * top)
    fig.suptitle(title)
    legend_outside(fig, [ax_e])
    return _png(fig)
