"""nfdi.viz.plots and .diagnostics: the paper's figure layout, torques, diagnostics, positions."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from viz_helpers import synthetic_result

from nfdi.errors import ConfigError, ShapeError
from nfdi.viz.diagnostics import diagnostics_figure
from nfdi.viz.plots import comparison_figure, paper_figure, save_figure, torque_figure


@pytest.fixture(scope="module")
def runs(two_link):
    """Two 60 s synthetic runs labelled like the paper's controllers."""
    a = synthetic_result(two_link, 60.0)
    b = synthetic_result(two_link, 60.0)
    return {"DNF": a, "DNN": b}


def test_paper_figure_first40_has_one_axis_per_joint(runs):
    """First-40-s figure: n axes, each with the DNF and DNN error curves over t ≤ 40 s."""
    fig = paper_figure(runs, window="first40", title="Fig. 1")
    assert isinstance(fig, Figure) and fig._suptitle.get_text() == "Fig. 1"
    assert len(fig.axes) == 4  # two joints, then their zoomed panels
    for j, ax in enumerate(fig.axes[:2]):
        lines = ax.get_lines()
        curves = [ln for ln in lines if ln.get_label() in ("DNF", "DNN")]
        assert [ln.get_label() for ln in curves] == ["DNF", "DNN"]
        x, y = curves[0].get_data()
        assert x[0] == 0.0 and x[-1] == pytest.approx(40.0)
        r = runs["DNF"]
        mask = r.t <= 40.0 + 1e-9
        np.testing.assert_allclose(y, (r.q - r.q_d)[mask, j])
    assert fig.axes[0].get_legend() is None and len(fig.legends) == 1  # outside the axes


def test_paper_figure_last10_window(runs):
    """Last-10-s figure covers [T − 10, T]."""
    fig = paper_figure(runs, window="last10")
    x, _ = fig.axes[1].get_lines()[0].get_data()
    assert x[0] == pytest.approx(50.0) and x[-1] == pytest.approx(60.0)


def test_paper_figure_single_result_and_bad_window(two_link):
    """A single Result is accepted; an unknown window names the valid ones."""
    r = synthetic_result(two_link, 5.0)
    assert len(paper_figure(r, window="all", zoom=False).axes) == 2
    with pytest.raises(ConfigError, match="auto, all, first40, last10"):
        paper_figure(r, window="middle")


def test_results_with_different_joint_counts_are_refused(two_link, ur5):
    """Overlaying a 2-joint and a 6-joint run is a ShapeError."""
    with pytest.raises(ShapeError, match="joints"):
        paper_figure({"a": synthetic_result(two_link, 2.0), "b": synthetic_result(ur5, 2.0)})


def test_torque_figure_steps_u(runs):
    """Torque figure: one axis per joint, u(k) held over [t_k, t_k+1) up to the last instant."""
    fig = torque_figure(runs)
    assert len(fig.axes) == 2
    x, y = fig.axes[0].get_lines()[0].get_data()
    np.testing.assert_allclose(x, runs["DNF"].t)
    np.testing.assert_allclose(y[:-1], runs["DNF"].u[:, 0])
    assert y[-1] == y[-2]  # the last torque, held to the end


def test_diagnostics_figure_panels(two_link):
    """Diagnostics: ‖Ŵ‖, p, h panels then one u_I/u_p/u_n axis per joint."""
    k = 250
    diags = {"W_norm": np.linspace(0, 1, k), "p": np.ones(k), "h": np.zeros(k),
             "u_I": np.ones((k, 2)), "u_p": np.zeros((k, 2)), "u_n": -np.ones((k, 2))}
    r = synthetic_result(two_link, 5.0, diagnostics=diags)
    fig = diagnostics_figure(r)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[:3] == [r"$\|\hat{W}\|_F$", "$p$", "$h$"] and len(fig.axes) == 5
    assert [ln.get_label() for ln in fig.axes[3].get_lines()] == ["$u_I$", "$u_p$", "$u_n$"]


def test_diagnostics_figure_needs_dnf_keys(two_link):
    """A run without DNF diagnostics gives a ConfigError listing the expected keys."""
    with pytest.raises(ConfigError, match="W_norm"):
        diagnostics_figure(synthetic_result(two_link, 2.0))


def test_comparison_figure_overlays_desired(runs):
    """Comparison: per joint, the desired q_d and each run's q."""
    fig = comparison_figure(runs, window="last10")
    assert len(fig.axes) == 2
    assert [ln.get_label() for ln in fig.axes[0].get_lines()] == ["desired $q_d$", "DNF", "DNN"]


def test_save_figure_writes_png_and_pdf(runs, tmp_path):
    """save_figure writes <stem>.png and <stem>.pdf with the right magic bytes."""
    png, pdf = save_figure(paper_figure(runs), tmp_path / "figs" / "fig1")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_diagnostics_figure_split_and_weight_rows(two_link):
    """u_Ic/u_Ia/u_p/u_n per joint and one ‖Ŵ_l‖ line per joint."""
    k = 250
    diags = {"W_norm": np.ones(k), "W_norm_joints": np.ones((k, 2)), "p": np.ones(k),
             "h": np.ones(k), **{key: np.ones((k, 2)) for key in ("u_Ic", "u_Ia", "u_p", "u_n")}}
    fig = diagnostics_figure(synthetic_result(two_link, 5.0, diagnostics=diags))
    assert [ax.get_ylabel() for ax in fig.axes[:4]] == [
        r"$\|\hat{W}\|_F$", r"$\|\hat{W}_l\|$ (row $l$)", "$p$", "$h$"]
    assert len(fig.axes[1].get_lines()) == 2
    assert [ln.get_label() for ln in fig.axes[4].get_lines()] == [
        "$u_{I,c}$", "$u_{I,a}$", "$u_p$", "$u_n$"]


def test_paper_figure_shades_disturbance_and_zooms(two_link):
    """first40: the disturbance window is shaded, a panel zooms t ≥ 15 s, e = q − q_d named."""
    r = synthetic_result(two_link, 60.0)
    r.meta["scenario"] = {"disturbances": [{"start": 20.0, "end": 25.0, "torque": [1, 1]}]}
    fig = paper_figure({"DNF": r, "DNN": r}, window="first40")
    ax = fig.axes[0]
    assert "$e_{1} = q_{1} - q_{d,1}$" in ax.get_ylabel()  # mathtext, no literal underscore
    assert [p.get_label() for p in ax.patches][:1] == ["disturbance"]
    zoom = fig.axes[2]  # joint 1's zoomed panel
    assert zoom.get_xlim() == pytest.approx((15.0, 40.0))
    x, _ = zoom.get_lines()[0].get_data()
    assert x.min() >= 15.0
    last10 = paper_figure(r, window="last10")  # [50, 60] s: no disturbance, none in the legend
    assert len(last10.axes) == 2
    assert [t.get_text() for t in last10.legends[0].get_texts()] == ["synthetic"]


def test_diagnostics_split_is_not_flattened_by_the_initial_transient(two_link):
    """A 1000× spike at t = 0 does not set the torque-split y-range (percentile limits)."""
    k = 250
    u = np.sin(np.linspace(0, 10, k))[:, None] * np.ones((1, 2))
    spike = u.copy()
    spike[0] = 1000.0  # one sample in the 4 k = 1000 of the panel
    diags = {"W_norm": np.ones(k), "u_Ic": spike, **{key: u for key in ("u_Ia", "u_p", "u_n")}}
    fig = diagnostics_figure(synthetic_result(two_link, 5.0, diagnostics=diags))
    lo, hi = fig.axes[1].get_ylim()
    assert hi < 10.0 and lo > -10.0
    assert any("99.8 %" in text.get_text() for text in fig.axes[1].texts)


def test_short_run_window_and_zoom_follow_its_length(two_link):
    """A 2-s run: the window is 0–2 s (not "first 40 s"), the zoom its second half, not empty."""
    r = synthetic_result(two_link, 2.0)
    fig = paper_figure(r)
    assert "whole run (0–2 s)" in fig._suptitle.get_text()
    assert "40" not in fig._suptitle.get_text()
    assert "whole run (0–2 s)" in paper_figure(r, window="first40")._suptitle.get_text()
    assert fig.axes[0].get_xlim() == pytest.approx((0.0, 2.0))
    zoom = fig.axes[2]
    assert zoom.get_xlim() == pytest.approx((1.0, 2.0)) and zoom.get_ylabel()
    x, _ = zoom.get_lines()[0].get_data()
    assert x.size > 10 and x.min() >= 1.0


def test_no_empty_zoom_when_every_run_ended_before_it(two_link):
    """A run that diverged at t = 0.04 s of a planned 60 s draws no zoom column."""
    r = _diverged(synthetic_result(two_link, 0.04), planned=60.0)
    fig = paper_figure(r, window="first40")
    assert len(fig.axes) == 2


def _diverged(result, planned, reason="joint 'joint2' speed |q̇| = 99 exceeds 50 rad/s"):
    result.meta.update(status="diverged", scenario={"duration": planned, "delta": 0.02},
                       divergence={"message": "closed loop diverged at t = 0.040 s (step 2): "
                                   + reason}, plant_name="two_link")
    return result


def test_diverged_run_is_marked_on_the_axes(two_link):
    """A diverged run: a line at its last instant on every axis, its time and reason shown."""
    r = _diverged(synthetic_result(two_link, 0.04), planned=2.0)
    fig = paper_figure(r)
    assert fig.axes[0].get_xlim() == pytest.approx((0.0, 2.0))  # the planned run
    for ax in fig.axes:
        marks = [ln for ln in ax.get_lines() if ln.get_xdata()[0] == pytest.approx(0.04)
                 and ln.get_linestyle() == ":"]
        assert marks, ax.get_ylabel()
    notes = [t.get_text() for t in fig.axes[0].texts]
    assert any("diverged at t = 0.04 s" in t for t in notes)
    assert "joint 'joint2' speed" in fig._suptitle.get_text()
    assert "two_link · synthetic · δ = 20 ms" in fig._suptitle.get_text()


def test_torque_figure_draws_the_effort_limits(two_link):
    """±τ̄ per joint from the plant's URDF (two_link: 1000 N·m), labelled once."""
    fig = torque_figure(synthetic_result(two_link, 2.0))
    for ax, limit in zip(fig.axes, two_link.effort_limit, strict=True):
        levels = sorted(ln.get_ydata()[0] for ln in ax.get_lines()
                        if ln.get_linestyle() == "--")
        assert levels == pytest.approx([-limit, limit])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["synthetic", "effort limit"]
    fig = torque_figure(synthetic_result(two_link, 2.0), limits=3.0)
    assert {abs(ln.get_ydata()[0]) for ln in fig.axes[0].get_lines()[1:]} == {3.0}
