"""What every `nfdi` sub-command shares: robot names before folders, inputs checked before
any output or extraction, one-line errors and notices, plain help, lists with spaces or
commas, units, and result files others can read."""

from __future__ import annotations

import json
import os
import warnings

import pytest

from nfdi.cli import build_parser, main

MASSLESS_TOOL_URDF = """<?xml version="1.0"?>
<robot name="massless_tool"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
<link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<joint name="tool_joint" type="fixed"><parent link="l1"/><child link="tool"/>
<origin xyz="0.5 0 0"/></joint>
<link name="tool"><inertial><mass value="0"/>
<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
</robot>"""


def subcommands() -> dict:
    """`nfdi`'s sub-command parsers by name."""
    return next(a for a in build_parser()._actions if a.dest == "command").choices


def test_a_folder_named_like_a_robot_does_not_shadow_it(tmp_path, monkeypatch, capsys):
    """`nfdi info ur5` with a folder ur5/ here (e.g. `--out ur5` of an earlier run) is UR5."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ur5").mkdir()
    assert main(["info", "ur5"]) == 0
    assert capsys.readouterr().out.startswith("robot 'ur5': 6 joints")


def test_simulate_ur5_out_ur5_writes_into_the_folder_named_like_the_robot(tmp_path,
                                                                          monkeypatch):
    """`nfdi simulate --robot ur5 --out ur5`: the robot is UR5, the results go into ur5/."""
    monkeypatch.chdir(tmp_path)
    rc = main(["simulate", "--robot", "ur5", "--out", "ur5", "--controller", "pd",
               "--duration", "0.02", "--no-figures"])
    assert rc == 0
    assert json.loads((tmp_path / "ur5" / "metrics.json").read_text())["status"] == "completed"


def test_a_folder_is_not_a_urdf_and_an_unknown_name_gets_did_you_mean(tmp_path, monkeypatch,
                                                                      capsys):
    """A folder that is no robot name says it is a folder; a typo gets the closest arm."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my_arm").mkdir()
    assert main(["info", "my_arm"]) == 2
    assert "'my_arm' is a folder here, not a URDF file" in capsys.readouterr().err
    assert main(["info", "ur55"]) == 2
    err = capsys.readouterr().err
    assert "no robot 'ur55' (did you mean ur5?)" in err and "anymal" not in err


@pytest.mark.parametrize("argv", [
    ["--payload", "abc"],                       # a bad stress
    ["--delta", "0.0015"],                      # δ not a multiple of the plant step
    ["--sensor-noise", "0.1,0.1,0.1"],          # neither 1 nor 2n values
    ["--html", "missing-folder/run.html"],      # a snapshot that could not be written
])
def test_simulate_checks_every_input_before_writing_or_extracting(tmp_path, monkeypatch,
                                                                   capsys, argv):
    """A bad input is refused before --out is created and before the sector model is
    extracted (which would take seconds to minutes)."""
    from nfdi.study.setup import ArmSetup

    def no_extraction(self, delta):
        raise AssertionError("extracted before the inputs were checked")

    monkeypatch.setattr(ArmSetup, "_load_or_extract", no_extraction)
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "--controller", "dnf", "--out", "out", *argv]) == 2
    assert "error:" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_compare_checks_its_controllers_before_creating_out(tmp_path, capsys):
    """`nfdi compare --controllers foo` names the valid ones and leaves no folder behind."""
    out = tmp_path / "cmp"
    assert main(["compare", "--controllers", "foo", "--out", str(out)]) == 2
    assert "unknown controllers ['foo']" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["simulate", "--duration", "-1"], "argument --duration: expected a finite number > 0"),
    (["simulate", "--controller", "foo"], "argument --controller: invalid choice: 'foo'"),
    (["simulate", "--plant", "bullet"], "argument --plant: invalid choice: 'bullet'"),
])
def test_a_bad_option_is_one_line_without_the_usage_block(argv, message, capsys):
    """argparse's errors: the message and where the options are, not 25 lines of usage."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "usage:" not in err and message in err
    assert err.splitlines() == [err.splitlines()[0], "(see 'nfdi simulate --help')"]


def test_simulate_takes_the_robot_as_its_first_argument():
    """`nfdi simulate ur5`, as `nfdi extract ur5` and `nfdi info ur5`; not both ways at once."""
    from nfdi.cli.simulate import robot_name
    from nfdi.errors import ConfigError

    parser = build_parser()
    assert robot_name(parser.parse_args(["simulate", "ur5"])) == "ur5"
    assert robot_name(parser.parse_args(["simulate", "--robot", "ur5"])) == "ur5"
    assert robot_name(parser.parse_args(["simulate"])) == "two_link"
    with pytest.raises(ConfigError, match="two robots given"):
        robot_name(parser.parse_args(["simulate", "ur5", "--robot", "panda"]))


@pytest.mark.parametrize(("command", "option"), [
    ("compare", "--controllers"), ("bench", "--controllers"), ("bench", "--arms"),
    ("bench", "--scenarios"),
])
def test_name_lists_take_spaces_commas_or_both(command, option):
    """compare and bench take `dnf pd-g`, `dnf,pd-g` and `dnf, pd-g ct` alike."""
    parser = build_parser()
    dest = option[2:]
    for given in (["dnf", "pd-g", "ct"], ["dnf,pd-g,ct"], ["dnf,", "pd-g", "ct"]):
        assert getattr(parser.parse_args([command, option, *given]), dest) == [
            "dnf", "pd-g", "ct"]


def test_help_texts_are_plain_text():
    """No reST markup and no private module in any --help; the controllers one per line;
    every --out says its default."""
    from nfdi.study.registry import available_controllers

    for name, parser in subcommands().items():
        text = parser.format_help()
        for markup in ("``", ":mod:", ":func:", ":class:", ":meth:", "nfdi.cli._"):
            assert markup not in text, (name, markup)
        out = next((a for a in parser._actions if "--out" in a.option_strings), None)
        if out is not None and out.default is not None:
            assert "default" in out.help, name
    lines = subcommands()["simulate"].format_help().splitlines()
    for controller in available_controllers():
        assert any(line.split()[:1] == [controller] for line in lines), controller


def test_extract_prints_the_model_simulate_uses(monkeypatch):
    """`nfdi extract ur5` extracts at ur5's δ of `nfdi simulate` (5 ms) with its samples."""
    import inspect

    import nfdi.fuzzy
    from nfdi.study.setup import ArmSetup

    seen = {}

    class Stop(Exception):
        pass

    def record(robot, box=None, **kwargs):
        seen.update(kwargs, n=robot.n)
        raise Stop

    monkeypatch.setattr(nfdi.fuzzy, "extract_sector_model", record)
    with pytest.raises(Stop):
        main(["extract", "ur5"])
    assert seen["n"] == 6 and seen["delta"] == 0.005  # was 0.02
    assert seen["samples"] == inspect.signature(ArmSetup).parameters["samples"].default


def test_info_prints_units(capsys):
    """`nfdi info` gives every column its unit, and gravity's."""
    assert main(["info", "two_link"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith("m/s²")
    assert lines[2].split() == ["[rad]", "[rad/s]", "[N·m]", "[kg]", "[N·m·s/rad]", "[N·m]"]


def test_a_library_notice_is_one_line_without_a_source_line(tmp_path, capsys):
    """An NfdiWarning (here: a URDF link of mass 0 with inertia) reaches a CLI user as
    `nfdi info: warning: …`, one line; the hook is gone once main returns."""
    urdf = tmp_path / "massless_tool.urdf"
    urdf.write_text(MASSLESS_TOOL_URDF)
    before = warnings.showwarning
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert main(["info", str(urdf)]) == 0
    assert warnings.showwarning is before
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("nfdi info: warning: ")
    assert "'tool' have mass 0" in err[0]


def test_export_of_a_text_file_says_what_it_is(tmp_path, capsys):
    """`nfdi export notes.txt`: not an nfdi Result, a text file — no numpy pickle advice."""
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\n")
    assert main(["export", str(notes)]) == 2
    err = capsys.readouterr().err
    assert "is not an nfdi Result: it is a text file, not an .npz archive" in err
    assert "allow_pickle" not in err


def test_locked_joint_error_names_the_robot_not_its_path(capsys):
    """`--locked-joints foo` on ur5 names example-robot-data 'ur5', not a site-packages path."""
    assert main(["simulate", "ur5", "--locked-joints", "foo", "--out", "x"]) == 2
    err = capsys.readouterr().err
    assert "example-robot-data 'ur5' has no joint 'foo'" in err and "site-packages" not in err


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_result_files_get_the_mode_the_umask_gives(tmp_path, umask):
    """metrics.json, result.npz, summary.md: 0666 less the umask, as open() and the figures
    (not the temporary file's 0600)."""
    from nfdi.study.files import atomic_save, atomic_write_text

    old = os.umask(umask)
    try:
        text = atomic_write_text(tmp_path / "metrics.json", "{}")
        data = atomic_save(tmp_path / "result.npz", lambda p: p.write_bytes(b"x"))
        with open(tmp_path / "figure.png", "w") as fh:
            fh.write("x")
    finally:
        os.umask(old)
    expected = 0o666 & ~umask
    for path in (text, data, tmp_path / "figure.png"):
        assert path.stat().st_mode & 0o777 == expected, path
