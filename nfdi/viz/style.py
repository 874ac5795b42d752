"""One figure style for every plot of nfdi: a stable line style per controller name, labels.

A controller's style follows from its *name*, so the same controller looks the same in every
figure (``nfdi simulate``, ``nfdi reproduce``, ``nfdi compare``, the benchmark suite's
report):

- the **base controller** picks the colour: controllers of one family share a hue, one shade
  each (computed torque: blues; discrete computed torque: purples; PD: oranges;
  Slotine–Li: greens; DNN: olives; the DNF: red, drawn bold and on top of the others);
- a **variant suffix** picks the line style: ``X`` solid, ``X+pred`` dashed, ``X+obs``
  dotted, ``X+pred+obs`` dash-dotted;
- a name of no known family gets a colour of :data:`SPARE_COLORS` chosen by a hash of the
  name (stable across runs and machines); a figure that would draw two rows alike gives the
  later ones the next spare colours (:func:`styles_for`), so rows in one figure never
  coincide.

Labels are mathtext (``$e_{1} = q_{1} - q_{d,1}$``) and legends sit outside the axes
(:func:`legend_outside`). :data:`LIMIT`, :data:`DESIRED`, :data:`ZERO` and
:data:`DISTURBANCE` style the lines and shades that are not controllers.
"""

from __future__ import annotations

import re
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

__all__ = [
    "DESIRED",
    "DISTURBANCE",
    "FAMILIES",
    "LIMIT",
    "SPARE_COLORS",
    "VARIANT_LINESTYLES",
    "ZERO",
    "LineStyle",
    "controller_style",
    "error_label",
    "legend_outside",
    "parse_controller_name",
    "position_label",
    "styles_for",
    "torque_label",
]


@dataclass(frozen=True)
class LineStyle:
    """How one row (a controller's curve) is drawn.

    Attributes:
        color: a ``#rrggbb`` colour.
        linestyle: a matplotlib line style (``"-"``, ``"--"``, ``":"``, ``"-."``).
        linewidth: points.
        zorder: drawing order (higher on top).
    """

    color: str
    linestyle: str = "-"
    linewidth: float = 1.3
    zorder: float = 2.0

    def kwargs(self) -> dict[str, Any]:
        """Keywords of ``Axes.plot`` / ``Axes.step``."""
        return {"color": self.color, "linestyle": self.linestyle,
                "linewidth": self.linewidth, "zorder": self.zorder}


#: Colour per base controller, grouped by family (a family shares a hue, one shade each).
FAMILIES: dict[str, dict[str, str]] = {
    "dnf": {"dnf": "#d62728", "dnf (hand)": "#7a0c0c"},
    "ct": {"ct-exact": "#08306b", "ct-nominal": "#2171b5", "ct-perturbed": "#6baed6",
           "ct": "#5b7fa6", "ct-integral": "#17becf", "ct-dob": "#0b7285"},
    "dct": {"dct-exact": "#3f007d", "dct-perturbed": "#9e9ac8", "dct": "#6a51a3"},
    "pd": {"pd-g": "#ff7f0e", "pd": "#fdae6b", "pid-g": "#a63603"},
    "slotine-li": {"slotine-li": "#2ca02c", "slotine-li-1ms": "#00441b"},
    "dnn": {"dnn": "#a6a614", "dnn-1ms": "#5c5c00"},
    "tdc": {"tdc": "#8c564b"},
    "smc": {"smc": "#e377c2"},
}
_COLORS = {name: color for family in FAMILIES.values() for name, color in family.items()}
#: Families whose rows are drawn bold and on top (the controller the figures are about).
HIGHLIGHTED = ("dnf",)

#: Line style per variant suffix (after the base name: ``dnf+pred``, ``ct-exact+obs``).
VARIANT_LINESTYLES: dict[str, str] = {"": "-", "+pred": "--", "+obs": ":", "+pred+obs": "-."}

#: Colours for names of no family (by hash) and for rows that would otherwise repeat.
SPARE_COLORS: tuple[str, ...] = ("#7f7f7f", "#1f77b4", "#9467bd", "#bcbd22", "#17becf",
                                 "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666",
                                 "#1b9e77", "#d95f02")

#: Effort limits (torque figures).
LIMIT = LineStyle("#555555", (0, (4, 2)), 0.9, 1.5)
#: The desired trajectory (position figures): wide and pale, under the runs.
DESIRED = LineStyle("#333333", "-", 2.6, 1.0)
#: The zero line of error axes.
ZERO = LineStyle("#999999", "-", 0.6, 1.0)
#: Shade of disturbance windows (``Axes.axvspan`` colour).
DISTURBANCE = "#dddddd"

_SUFFIX_RE = re.compile(r"(\+[a-z]+)+$")
_QUALIFIER_RE = re.compile(r"\s*(\(.*?\)|δ\s*=.*|\bseed\b.*)$")


def parse_controller_name(name: str) -> tuple[str, str]:
    """(base, variant) of a row's name: ``"ct-exact+obs"`` → ``("ct-exact", "+obs")``.

    Case and trailing qualifiers are ignored (``"DNF (δ = 20 ms)"`` and ``"DNF (seed 0)"``
    are ``dnf``), except ``(hand)``, which names a base of its own (``dnf (hand)``, the DNF
    with the paper arm's hand-tuned gains).
    """
    text = name.strip().lower()
    hand = "(hand)" in text
    text = text.replace("(hand)", " ").strip()
    variant = ""
    head = text.split()[0] if text.split() else ""
    match = _SUFFIX_RE.search(head)
    if match:
        variant, head = match.group(0), head[: match.start()]
    variant = "".join(sorted(set(re.findall(r"\+[a-z]+", variant)),
                             key=lambda v: (v != "+pred", v)))
    base = _QUALIFIER_RE.sub("", head).strip()
    return (f"{base} (hand)" if hand else base), variant


def _known(base: str) -> str | None:
    """The known base a name derives from: itself, else its longest known ``-``-prefix
    (``dnf-panda`` → ``dnf``, ``pd-soft`` → ``pd``), else None."""
    parts = base.split("-")
    for k in range(len(parts), 0, -1):
        head = "-".join(parts[:k])
        if head in _COLORS:
            return head
    return None


def _family(base: str) -> str | None:
    known = _known(base)
    for family, members in FAMILIES.items():
        if known in members:
            return family
    return None


def controller_style(name: str) -> LineStyle:
    """The style of a row named ``name`` (a controller name, possibly with a variant suffix).

    Known bases take their family's shade (:data:`FAMILIES`), as do names that extend one
    (``dnf-panda`` is drawn as ``dnf``); others a spare colour chosen by a CRC-32 of the base
    name (stable everywhere). The variant picks the line style
    (:data:`VARIANT_LINESTYLES`; an unknown suffix is dash-dot-dotted). DNF rows are bold
    and on top.
    """
    base, variant = parse_controller_name(name)
    color = _COLORS.get(_known(base) or "")
    if color is None:
        color = SPARE_COLORS[zlib.crc32(base.encode("utf-8")) % len(SPARE_COLORS)]
    linestyle = VARIANT_LINESTYLES.get(variant, (0, (3, 1, 1, 1, 1, 1)))
    family = _family(base)
    if family in HIGHLIGHTED:
        return LineStyle(color, linestyle, 1.9, 4.0)
    return LineStyle(color, linestyle)


def styles_for(names: Sequence[str], hints: Sequence[str | None] | None = None
               ) -> list[LineStyle]:
    """Styles of a figure's rows, distinct within the figure.

    Row i is styled by its name, or by ``hints[i]`` (the run's controller name from its
    ``meta``) when the name belongs to no family and the hint does, or when the hint refines
    the name (label ``"DNN (δ = 1 ms)"``, controller ``dnn-1ms``); the name's variant suffix
    is kept. A row whose (colour, line style) an earlier row already has takes the next
    unused spare colour.
    """
    out: list[LineStyle] = []
    for i, name in enumerate(names):
        hint = hints[i] if hints is not None and i < len(hints) else None
        style = controller_style(_preferred(name, hint))
        taken = {(s.color, s.linestyle) for s in out}
        if (style.color, style.linestyle) in taken:
            spare = next((c for c in SPARE_COLORS if (c, style.linestyle) not in taken
                          and c not in {s.color for s in out}), None)
            style = replace(style, color=spare or style.color,
                            linestyle=style.linestyle if spare else ":")
        out.append(style)
    return out


def _preferred(name: str, hint: str | None) -> str:
    """The name to style a row by: the label, or the run's controller name (see styles_for)."""
    if not hint:
        return name
    base, variant = parse_controller_name(name)
    hint_base, hint_variant = parse_controller_name(hint)
    if _family(hint_base) is None:
        return name
    if _family(base) is None or hint_base.startswith(base + "-"):
        return hint_base + (variant or hint_variant)
    return name


# --------------------------------------------------------------------------- labels
def error_label(j: int, unit: str = "rad", name: str | None = None) -> str:
    """``$e_{j} = q_{j} - q_{d,j}$ [unit]`` (joint j counted from 1), then the joint's name."""
    text = f"$e_{{{j}}} = q_{{{j}}} - q_{{d,{j}}}$ [{unit}]"
    return f"{text}\n{name}" if name else text


def position_label(j: int, name: str | None = None) -> str:
    """``$q_{j}$ [rad]`` and the joint's name."""
    text = f"$q_{{{j}}}$ [rad]"
    return f"{text}\n{name}" if name else text


def torque_label(j: int, name: str | None = None, what: str = "u") -> str:
    """``$u_{j}$ [N·m]`` (``what`` the symbol's base) and the joint's name."""
    text = f"${what}_{{{j}}}$ [N·m]"
    return f"{text}\n{name}" if name else text


def legend_outside(fig: Any, axes: Iterable[Any], *, title: str | None = None) -> Any:
    """One figure legend outside the axes, gathering every labelled artist once.

    Up to :data:`LEGEND_BELOW` entries sit in one row below the axes; more go in a column
    right of them. Needs a figure with ``layout="constrained"`` (the axes shrink to make
    room). Returns the Legend, or None when nothing is labelled.
    """
    handles, labels = [], []
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels and not label.startswith("_"):
                handles.append(handle)
                labels.append(label)
    if not labels:
        return None
    if len(labels) <= LEGEND_BELOW:
        loc, ncols = "outside lower center", len(labels)
    else:
        loc, ncols = "outside right upper", 1 if len(labels) <= 16 else 2
    return fig.legend(handles, labels, loc=loc, fontsize="small", ncols=ncols, title=title,
                      title_fontsize="small", frameon=False)


#: Legends of at most this many entries go in one row below the axes (more: right of them).
LEGEND_BELOW = 5
