"""One entry point for figures of runs: :func:`plot` (``Result.plot``) and :func:`compare`.

    fig = result.plot()                      # tracking errors, the whole run
    fig = result.plot("torques")             # with the effort limits
    fig = nfdi.viz.compare([r_dnf, r_pd])    # two controllers overlaid, labelled by name
    fig.savefig("errors.png")                # or nfdi.viz.save_figure(fig, "errors")

``kind`` is one of :data:`KINDS`: ``"errors"`` (:func:`~nfdi.viz.plots.paper_figure`),
``"positions"`` (:func:`~nfdi.viz.plots.comparison_figure`), ``"torques"``
(:func:`~nfdi.viz.plots.torque_figure`), ``"diagnostics"``
(:func:`~nfdi.viz.diagnostics.diagnostics_figure`, DNF runs); other keywords go to that
function (``window``, ``title``, ``zoom``, ``degrees``, ``limits``, ``duration``).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from matplotlib.figure import Figure

from nfdi.errors import ConfigError, InvalidChoiceError
from nfdi.viz.diagnostics import diagnostics_figure
from nfdi.viz.plots import comparison_figure, paper_figure, torque_figure
from nfdi.viz.runs import controller_name

if TYPE_CHECKING:  # annotations only
    from nfdi.sim.result import Result

__all__ = ["KINDS", "compare", "plot", "run_labels"]

#: What a figure draws → the function drawing it.
KINDS = {"errors": paper_figure, "positions": comparison_figure, "torques": torque_figure,
         "diagnostics": diagnostics_figure}


def plot(results: Result | Mapping[str, Result], kind: str = "errors", **options: Any) -> Figure:
    """The ``kind`` figure of a Result or a ``{label: Result}`` mapping.

    Args:
        results: a Result, or ``{label: Result}`` overlaid.
        kind: ``"errors"``, ``"positions"``, ``"torques"`` or ``"diagnostics"``.
        **options: keywords of the figure function (``window``, ``title``, ...).

    Returns:
        The matplotlib Figure (not shown: ``fig.savefig(...)``, or display it in a notebook).
    """
    if kind not in KINDS:
        raise InvalidChoiceError("kind", kind, tuple(KINDS))
    return KINDS[kind](results, **options)


def run_labels(results: Sequence[Result]) -> list[str]:
    """A label per run: its controller name, then its δ where names repeat, then ``#k``."""
    names = [controller_name(r) or f"run {i + 1}" for i, r in enumerate(results)]
    counts = Counter(names)
    labels = []
    for name, r in zip(names, results, strict=True):
        delta = ((getattr(r, "meta", None) or {}).get("scenario") or {}).get("delta")
        labels.append(f"{name} (δ = {1e3 * float(delta):g} ms)"
                      if counts[name] > 1 and delta is not None else name)
    seen: Counter = Counter()
    out = []
    for label in labels:
        seen[label] += 1
        out.append(label if labels.count(label) == 1 else f"{label} #{seen[label]}")
    return out


def compare(results: Sequence[Result] | Mapping[str, Result], kind: str = "errors", *,
            labels: Sequence[str] | None = None, **options: Any) -> Figure:
    """Several runs overlaid in one figure, each in its controller's style.

    Args:
        results: Results (labelled by :func:`run_labels`, or ``labels``) or a
            ``{label: Result}`` mapping.
        kind: see :func:`plot`.
        labels: one label per Result (a sequence only).
        **options: keywords of the figure function.

    Raises:
        ConfigError: no run, or ``labels`` of the wrong length.
    """
    if isinstance(results, Mapping):
        runs = dict(results)
    else:
        seq = list(results)
        if not seq:
            raise ConfigError("compare needs at least one Result")
        names = run_labels(seq) if labels is None else [str(s) for s in labels]
        if len(names) != len(seq):
            raise ConfigError(f"compare got {len(seq)} results and {len(names)} labels")
        runs = dict(zip(names, seq, strict=True))
    return plot(runs, kind, **options)
