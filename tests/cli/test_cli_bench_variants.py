"""`nfdi bench --controllers`: the named controllers bring their variants into the scenarios
they belong to (X+pred in the latency ones, X+obs / X-raw in encoder); --no-variants runs
exactly the named rows. The plan is built, not run."""

import pytest

from nfdi.cli import build_parser, main
from nfdi.cli.bench import plan_of


def _plan(*argv):
    args = build_parser().parse_args(["bench", "--arms", "two_link", "--seeds", "1", *argv])
    return {(s.controller, s.scenario) for s in plan_of(args)}


def test_named_controllers_bring_their_variants():
    runs = _plan("--controllers", "dnf", "ct-perturbed", "--scenarios", "latency-2ms")
    assert {c for c, _ in runs} == {"dnf", "ct-perturbed", "dnf+pred", "ct-perturbed+pred"}
    runs = _plan("--controllers", "dnf", "pd-g", "--scenarios", "nominal", "encoder")
    assert {c for c, s in runs if s == "encoder"} == {"dnf", "pd-g", "dnf+obs", "dnf-raw",
                                                       "pd-g+obs"}
    assert {c for c, s in runs if s == "nominal"} == {"dnf", "pd-g"}  # no variant there


def test_no_variants_runs_exactly_the_named_rows():
    runs = _plan("--controllers", "dnf", "ct-perturbed", "--scenarios", "latency-2ms",
                 "--no-variants")
    assert {c for c, _ in runs} == {"dnf", "ct-perturbed"}
    named = _plan("--controllers", "dnf+pred", "--scenarios", "latency-2ms", "nominal",
                  "--no-variants")
    assert named == {("dnf+pred", "latency-2ms")}  # a variant named runs, in its scenarios
    assert _plan("--controllers", "dnf+pred", "--scenarios", "latency-2ms") == named


def test_the_default_list_likewise():
    runs = _plan("--scenarios", "latency-2ms")
    assert {"dnf+pred", "ct-perturbed+pred", "smc+pred"} <= {c for c, _ in runs}
    bare = _plan("--scenarios", "latency-2ms", "--no-variants")
    assert bare == {(c, s) for c, s in runs if not c.endswith("+pred")} and bare


def test_help_says_it(capsys):
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--no-variants" in text and "brings its registered variants" in text
