"""nfdi.cli.snapshot: `nfdi snapshot RESULT.npz -o run.html` and the --html helpers."""

from __future__ import annotations

import argparse

import pytest
from viz_helpers import synthetic_result

from nfdi.cli import snapshot as snapshot_cli


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="nfdi")
    snapshot_cli.register(parser.add_subparsers(dest="command"))
    return parser


def test_snapshot_command_writes_html(two_link, tmp_path, capsys):
    """The sub-command loads a saved Result, rebuilds its robot and writes the HTML."""
    saved = synthetic_result(two_link, 3.0).save(tmp_path / "run.npz")
    args = _parser().parse_args(["snapshot", str(saved), "-o", str(tmp_path / "out.html"),
                                 "--fps", "10", "--no-traces"])
    assert args.func(args) == 0
    page = (tmp_path / "out.html").read_text()
    assert "MeshCat.Viewer" in page
    err = capsys.readouterr().err
    assert "31 frames at 10 fps" in err


def test_snapshot_default_output_next_to_result(two_link, tmp_path):
    """Without -o the HTML is written beside the Result with a .html suffix."""
    saved = synthetic_result(two_link, 1.0).save(tmp_path / "r.npz")
    args = _parser().parse_args(["snapshot", str(saved)])
    assert args.func(args) == 0
    assert (tmp_path / "r.html").stat().st_size > 100_000


def test_html_arguments_for_other_commands(two_link, tmp_path):
    """add_html_arguments + write_html let `simulate`/`reproduce` offer --html."""
    parser = argparse.ArgumentParser()
    snapshot_cli.add_html_arguments(parser)
    args = parser.parse_args([])
    assert args.html is None and snapshot_cli.write_html(None, args) is None
    args = parser.parse_args(["--html", str(tmp_path / "s.html"), "--html-fps", "5"])
    info = snapshot_cli.write_html(synthetic_result(two_link, 2.0), args)
    assert info.frames == 11 and info.path.exists()


def test_missing_result_file_is_an_nfdi_error(tmp_path):
    """A missing RESULT file raises SerializationError (the CLI maps it to exit code 2)."""
    from nfdi.errors import SerializationError

    args = _parser().parse_args(["snapshot", str(tmp_path / "nope.npz")])
    with pytest.raises(SerializationError, match=r"nope\.npz"):
        args.func(args)
