"""nfdi.viz.style: one stable, distinct line style per row a suite figure draws."""

from __future__ import annotations

import numpy as np

from nfdi.viz.style import (
    FAMILIES,
    controller_style,
    error_label,
    parse_controller_name,
    styles_for,
)

#: today's suite controllers, the baselines planned next, and the hand-tuned DNF
BASES = ("dnf", "dnn", "dnn-1ms", "ct-exact", "ct-nominal", "ct-perturbed", "dct-exact",
         "dct-perturbed", "pd-g", "slotine-li", "slotine-li-1ms",
         "pid-g", "ct-integral", "ct-dob", "tdc", "smc")
MODEL_BASED = tuple(b for b in BASES if not b.startswith("dnn"))
#: every row: the bases, "dnf (hand)", and the +pred, +obs, +pred+obs rows of the model-based
ROWS = (*BASES, "dnf (hand)",
        *(f"{b}{v}" for b in MODEL_BASED for v in ("+pred", "+obs", "+pred+obs")))


def _lab(color: str) -> np.ndarray:
    """CIELAB (D65) of an sRGB hex colour."""
    rgb = np.array([int(color[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                    [0.0193, 0.1192, 0.9505]]) @ lin / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16 / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_every_suite_row_has_its_own_colour_and_line_style():
    """59 rows (16 bases, dnf (hand), 3 variants of 14 model-based): 59 distinct pairs."""
    pairs = {(controller_style(r).color, controller_style(r).linestyle) for r in ROWS}
    assert len(ROWS) == 59 and len(pairs) == len(ROWS)


def test_base_colours_are_far_apart():
    """Any two bases differ by ΔE*76 ≥ 15 in CIELAB (clearly distinct side by side)."""
    colors = {b: controller_style(b).color for b in (*BASES, "dnf (hand)")}
    assert len(set(colors.values())) == len(colors)
    worst = min(np.linalg.norm(_lab(colors[a]) - _lab(colors[b]))
                for i, a in enumerate(colors) for b in list(colors)[i + 1:])
    assert worst >= 15.0


def test_variants_keep_the_base_colour_and_dnf_is_highlighted():
    """+pred/+obs change only the line style; DNF rows are bold and drawn on top."""
    base = controller_style("ct-exact")
    assert controller_style("ct-exact+obs").color == base.color
    assert {controller_style(f"ct-exact{v}").linestyle for v in ("", "+pred", "+obs")} == {
        "-", "--", ":"}
    dnf = controller_style("dnf+pred")
    assert dnf.linewidth > base.linewidth and dnf.zorder > base.zorder
    assert controller_style("dnf (hand)").linewidth == dnf.linewidth


def test_names_parse_case_and_qualifiers_away():
    """Figure labels map to their controller: case, "(δ = …)" and "(seed k)" are dropped."""
    assert parse_controller_name("DNF (δ = 20 ms)") == ("dnf", "")
    assert parse_controller_name("DNF (seed 0)") == ("dnf", "")
    assert parse_controller_name("dnf+obs+pred") == ("dnf", "+pred+obs")
    assert parse_controller_name("dnf (hand)") == ("dnf (hand)", "")
    assert all(name in FAMILIES[f] for f in FAMILIES for name in FAMILIES[f])


def test_unknown_names_are_stable_and_a_figure_never_repeats_a_style():
    """An unknown name's style is the same every call; a figure's rows never coincide."""
    assert controller_style("my-ctrl") == controller_style("my-ctrl")
    assert controller_style("dnf-panda") == controller_style("dnf")  # a named DNF is a DNF
    styles = styles_for(["DNF", "DNF", "a", "b", "c"])
    assert len({(s.color, s.linestyle) for s in styles}) == 5
    hinted = styles_for(["DNN (δ = 20 ms)", "DNN (δ = 1 ms)"], ["dnn", "dnn-1ms"])
    assert [s.color for s in hinted] == [controller_style("dnn").color,
                                         controller_style("dnn-1ms").color]


def test_error_label_is_mathtext():
    """e_1 = q_1 − q_{d,1} in mathtext, the unit and the joint's name."""
    assert error_label(1, "rad", "shoulder") == "$e_{1} = q_{1} - q_{d,1}$ [rad]\nshoulder"
