"""The names the suite's pages show (nfdi.bench.names) and the rows that are not the DNF's
rivals: dnf-hand is keyed ``dnf-hand`` and shown "dnf (hand)", ranked but never a baseline
of the DNF's W/T/L, losses, best rival or snapshots."""

from nfdi.bench.leaderboard import cells_of, leaderboard_markdown, wtl_outcomes
from nfdi.bench.losses import best_rival_markdown, losses_markdown
from nfdi.bench.names import display_name


def _run(controller, score, seed=0):
    return {"key": f"two_link-nominal-{controller}-s{seed}", "arm": "two_link",
            "scenario": "nominal", "controller": controller, "seed": seed, "delta": 0.005,
            "control_delta": 0.005, "duration": 3.0, "status": "completed",
            "diverged_at": None, "score": score, "n": 2, "joints": ["a", "b"],
            "default_delta": 0.005,
            "metrics": {"saturation": 0.0, "saturation_first": 0.1, "rms": [score, score],
                        "max_error": [2 * score, score], "settling": [0.2, 0.3],
                        "torque_variation": [0.01, 0.005], "sign_flips": [4.0, 2.0],
                        "peak_speed": [1.0, 0.5]}}


def _records():
    """The hand-tuned twin far better than the rule's dnf; pid-g worse than both."""
    return ([_run("dnf", 0.01 + 1e-4 * s, seed=s) for s in range(3)]
            + [_run("dnf-hand", 0.001 + 1e-5 * s, seed=s) for s in range(3)]
            + [_run("pid-g", 0.05 + 1e-4 * s, seed=s) for s in range(3)])


DEFAULTS = {"two_link": 0.005}


def test_display_name_maps_the_hand_row_only():
    assert display_name("dnf-hand") == "dnf (hand)"
    assert [display_name(n) for n in ("dnf", "dnf+pred", "ct-exact", "my-urdf-ctrl")] == \
        ["dnf", "dnf+pred", "ct-exact", "my-urdf-ctrl"]


def test_dnf_hand_is_no_rival_of_the_dnf():
    """It would be an L (its interval entirely below dnf's) if it were counted: it is not —
    in the W/T/L rows, the losses paragraph and the best non-oracle rival."""
    cells = cells_of(_records())
    rows = wtl_outcomes(cells, DEFAULTS)["nominal"]
    assert list(rows) == ["pid-g"] and rows["pid-g"]["two_link"][0] == "win"
    said = losses_markdown(cells, DEFAULTS)
    assert "loses 0 arm × baseline comparisons" in said and "dnf (hand)" not in said
    assert "| two_link | pid-g |" in best_rival_markdown(cells, DEFAULTS)
    page = leaderboard_markdown(cells, DEFAULTS)
    assert "| pid-g | W | 1/0/0/0 |" in page and "| dnf (hand) | L |" not in page
    assert "dnf (hand): the DNF with the two-link arm's hand-tuned gains" in page


def test_snapshots_take_the_best_rival_not_the_twin():
    from nfdi.bench.report import _snapshot_runs

    assert {rec["controller"] for _, rec in _snapshot_runs(_records())} == {"dnf", "pid-g"}


def test_pages_show_dnf_hand_as_dnf_hand_keys_stay(tmp_path):
    """leaderboard.md / .tex, report.html and the step-time table show "dnf (hand)"; the data
    files runs.csv and summary.csv keep the registry name (the key they join on)."""
    from nfdi.bench.report import write_outputs
    from nfdi.bench.step_times import step_time_markdown

    paths = write_outputs(_records(), tmp_path, figures=True)
    for name in ("leaderboard.md", "leaderboard.tex"):
        text = paths[name].read_text()
        assert "dnf (hand)" in text and "dnf-hand" not in text, name
    summary = paths["summary.csv"].read_text()
    assert ",dnf-hand," in summary and "dnf (hand)" not in summary
    page = paths["report.html"].read_text()
    ranked = page.split('id="rankings"')[1]
    assert "<td>dnf (hand)</td>" in ranked
    # the methods name the registry name once, as such; nothing else shows it
    assert page.replace("registry name <code>dnf-hand</code>", "").count("dnf-hand") == 0
    runs = paths["runs.csv"].read_text()
    assert "two_link-nominal-dnf-hand-s0" in runs and ",dnf-hand," in runs
    assert "dnf (hand)" not in runs
    steps = step_time_markdown({"two_link": {"dnf": 50.0, "dnf-hand": 51.0},
                                "ur5": {"dnf": 40.0}})
    assert steps.splitlines()[0] == "| controller | two_link | ur5 |"
    assert "| dnf | 50 | 40 |" in steps and "| dnf (hand) | 51 | — |" in steps
