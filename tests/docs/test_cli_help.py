"""docs/src/cli.md's `nfdi … --help` blocks list the options the commands have
(docs/build_cli_help.py refreshes them)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def build_cli_help():
    spec = importlib.util.spec_from_file_location("build_cli_help",
                                                  ROOT / "docs" / "build_cli_help.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_subcommand_has_a_help_block(build_cli_help):
    """cli.md shows `nfdi --help` and the --help of every sub-command."""
    from nfdi.cli import SUBCOMMANDS

    shown = {cmd for cmd, _ in build_cli_help.blocks(build_cli_help.CLI_PAGE.read_text())}
    assert shown == {"nfdi", *(f"nfdi {name}" for name in SUBCOMMANDS)}


def test_help_blocks_list_the_commands_options(build_cli_help, capsys):
    """Each block's option names are those of the command (layout aside)."""
    assert build_cli_help.main(["--check"]) == 0, capsys.readouterr().out


def test_a_missing_option_makes_a_block_stale(build_cli_help):
    """The check sees an option the page does not show."""
    shown = build_cli_help.help_text("nfdi info")
    assert build_cli_help.options(shown) >= {"-h", "--help", "--package-dir"}
    trimmed = "\n".join(line for line in shown.splitlines() if "--package-dir" not in line)
    assert build_cli_help.options(trimmed) != build_cli_help.options(shown)
