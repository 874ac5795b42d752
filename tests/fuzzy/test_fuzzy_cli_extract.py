"""Tests of the ``nfdi extract`` sub-command (nfdi/cli/extract.py) and resolve_robot."""

from __future__ import annotations

import argparse

from nfdi.cli import extract
from nfdi.cli._robot_arg import resolve_robot
from nfdi.fuzzy import load_model
from nfdi.robot import shipped_robot_path


def _run(argv):
    parser = argparse.ArgumentParser()
    extract.register(parser.add_subparsers())
    args = parser.parse_args(["extract", *argv])
    return args.func(args)


def test_extract_two_link_prints_summary_and_saves(tmp_path, capsys):
    """`nfdi extract two_link` prints p = 5, 32 rules, PASS and saves a loadable model."""
    out = tmp_path / "tl.npz"
    assert _run(["two_link", "--samples", "512", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "p = 5 premises" in text and "m = 32 rules" in text and "PASS" in text
    assert load_model(out).n_rules == 32


def test_extract_paper_additive(capsys):
    """--premises paper --structure additive gives 10 rules."""
    assert _run(["two_link", "--samples", "256", "--premises", "paper",
                 "--structure", "additive"]) == 0
    assert "m = 10 rules" in capsys.readouterr().out


def test_resolve_robot_spellings():
    """two_link, a URDF path and an example-robot-data name all resolve."""
    assert resolve_robot("two_link").name == "two_link"
    assert resolve_robot(str(shipped_robot_path("two_link"))).n == 2
    assert resolve_robot("double_pendulum").n == 2
