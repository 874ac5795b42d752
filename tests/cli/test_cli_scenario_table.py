"""docs/src/cli.md's "Scenario field ↔ CLI flag" table is complete and true, so that a new
Scenario field or `nfdi simulate` flag cannot be forgotten, and Python takes the CLI's names."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from nfdi.sim.scenario import Scenario
from nfdi.sim.scenario_keywords import ARM_SHORTHANDS, FIELD_ALIASES, PERIOD_ALIASES

CLI_PAGE = Path(__file__).resolve().parents[2] / "docs" / "src" / "cli.md"
FLAG = re.compile(r"--[a-z][a-z-]*")
CODE = re.compile(r"`([^`]+)`")

#: a value for each alias, to check that Python takes it (a new alias adds one here)
ALIAS_VALUES = {"latency": 0.004, "measurement_delay": 1, "delay_steps": 2, "noise_q": 1e-3,
                "noise_v": 1e-2, "payload": 1.5}


def tables() -> tuple[list[list[str]], list[list[str]]]:
    """(field rows, other-option rows) of the page's "Scenario field ↔ CLI flag" section."""
    text = CLI_PAGE.read_text(encoding="utf-8")
    section = text.split("## Scenario field ↔ CLI flag", 1)[1].split("\n## ", 1)[0]
    found: list[list[list[str]]] = [[]]
    for line in section.splitlines():
        if line.startswith("|---"):
            continue  # the header's underline
        if line.startswith("|"):
            found[-1].append([c.strip() for c in line.strip("|").split("|")])
        elif found[-1] and line.strip():
            found.append([])
    field_rows, other_rows = [t[1:] for t in found if t][:2]  # without the header rows
    return field_rows, other_rows


def simulate_flags() -> dict[str, str]:
    """Every long option of `nfdi simulate` → its argparse group's title."""
    from nfdi.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    parser = sub.choices["simulate"]
    flags = {}
    for group in parser._action_groups:
        for action in group._group_actions:
            for flag in action.option_strings:
                if flag.startswith("--") and flag != "--help":
                    flags[flag] = group.title
    return flags


def test_every_scenario_field_has_one_row():
    """The field column lists each Scenario field exactly once, and nothing else."""
    fields = [CODE.findall(row[0])[0] for row in tables()[0]]
    assert sorted(fields) == sorted(f.name for f in dataclasses.fields(Scenario))
    assert len(fields) == len(set(fields))


def test_every_simulate_flag_has_one_row():
    """Each `nfdi simulate` option is in exactly one row of the two tables (a flag of the
    stresses group is a Scenario field's unless the second table says what it is), and each
    flag of the tables exists."""
    field_rows, other_rows = tables()
    listed = [f for row in field_rows for f in FLAG.findall(row[1])]
    listed += [f for row in other_rows for f in FLAG.findall(row[0])]
    flags = simulate_flags()
    assert sorted(listed) == sorted(flags), (set(flags) - set(listed), set(listed) - set(flags))
    others = {f for row in other_rows for f in FLAG.findall(row[0])}
    stress = {f for f, g in flags.items() if g.startswith("own references, stresses")}
    assert stress - others <= {f for row in field_rows for f in FLAG.findall(row[1])}


def test_first_flag_of_a_row_follows_the_convention():
    """A field's first flag is --FIELD(-PART), --no-FIELD, or one of the row's aliases."""
    for row in tables()[0]:
        field = CODE.findall(row[0])[0].replace("_", "-")
        flags = FLAG.findall(row[1])
        aliases = [a.replace("_", "-") for a in CODE.findall(row[2])]
        if not flags:
            assert row[1] == "—" and row[3], f"{field}: no flag, and no reason given"
            continue
        first = flags[0]
        assert (first == f"--{field}" or first.startswith(f"--{field}-")
                or first == f"--no-{field}" or first[2:] in aliases), (field, first)


def test_aliases_are_the_codes_and_python_takes_them(two_link):
    """The alias column is FIELD_ALIASES ∪ ARM_SHORTHANDS (alias → its row's field), each
    alias has its flag in the row, and arm.scenario(alias=value) sets the field."""
    from nfdi.study import ArmSetup

    documented = {}
    for row in tables()[0]:
        field = CODE.findall(row[0])[0]
        for alias in CODE.findall(row[2]):
            documented[alias] = field
            assert f"--{alias.replace('_', '-')}" in FLAG.findall(row[1]), alias
    assert documented == {**FIELD_ALIASES, **ARM_SHORTHANDS}
    arm = ArmSetup(two_link)
    plain = arm.scenario(1.0)
    assert set(ALIAS_VALUES) == set(documented)
    for alias, value in ALIAS_VALUES.items():
        changed = arm.scenario(1.0, **{alias: value})
        field = documented[alias]
        assert getattr(changed, field) != getattr(plain, field), alias


@pytest.mark.parametrize("alias", sorted(FIELD_ALIASES))
def test_scenario_itself_takes_the_aliases_that_need_no_arm(alias):
    """Scenario(..., latency=0.004) is Scenario(..., measurement_latency=0.004), and
    Scenario(..., delay_steps=2) is measurement_latency = 2 δ (a period alias)."""
    value = ALIAS_VALUES[alias]
    field = FIELD_ALIASES[alias]
    want = value * 0.02 if alias in PERIOD_ALIASES else value  # δ = 0.02 s, the default
    assert getattr(Scenario(duration=1.0, **{alias: value}), field) == want
    assert getattr(Scenario(duration=1.0).replace(**{alias: value}), field) == want
