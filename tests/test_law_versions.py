"""Law versions: a change to the sources a law runs comes with a LAW_VERSION bump (or a
deliberate refresh), and every run records the versions that made it."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import law_sources  # tests/law_sources.py: the sources of each law and their hashes

ROOT = Path(__file__).resolve().parents[1]


def test_sources_of_each_law_match_its_version():
    """Each law's source files hash as tests/data/law_sources.json says, at the version it
    says; the message names the files and what to bump (tests/law_sources.py)."""
    assert law_sources.problems(law_sources.current(), law_sources.committed()) == []


def test_a_changed_source_without_a_bump_is_reported_with_what_to_do():
    """The check itself: a changed hash at the same version names the file, the version to
    set and the refresh command; after a bump only the refresh is asked for."""
    now = law_sources.current()
    saved = copy.deepcopy(now)
    saved["nfdi.control.dnf"]["sources"]["nfdi/control/dnf.py"] = "0" * 64
    [message] = law_sources.problems(now, saved)
    assert "nfdi/control/dnf.py changed" in message
    assert f"LAW_VERSION = {now['nfdi.control.dnf']['version'] + 1} in nfdi.control.dnf" in message
    assert law_sources.REFRESH in message
    now["nfdi.control.dnf"]["version"] += 1
    [message] = law_sources.problems(now, saved)
    assert "refresh the hashes" in message and "set LAW_VERSION" not in message


def test_hash_ignores_line_endings(tmp_path):
    """A checkout with CRLF line endings hashes like the LF one."""
    lf, crlf = tmp_path / "lf.py", tmp_path / "crlf.py"
    lf.write_bytes(b"x = 1\ny = 2\n")
    crlf.write_bytes(b"x = 1\r\ny = 2\r\n")
    assert law_sources.source_hash(lf) == law_sources.source_hash(crlf)


def test_every_law_module_is_listed():
    """Every module of nfdi that defines LAW_VERSION has its sources in law_sources.LAWS."""
    defining = {".".join(p.relative_to(ROOT).with_suffix("").parts)
                for p in (ROOT / "nfdi").rglob("*.py")
                if re.search(r"^LAW_VERSION = \d+", p.read_text(), re.MULTILINE)}
    assert defining == set(law_sources.LAWS)
    for law in defining:
        version = law_sources.law_version(law)
        assert isinstance(version, int) and version >= 1, law


def test_registry_and_built_controllers_agree_on_the_law_version():
    """The version a run's digest uses (the registry's law module) is the built controller's."""
    from nfdi.study import ArmSetup
    from nfdi.study.registry import _REGISTRY, law_version

    arm = ArmSetup.paper()
    ours = [name for name, e in _REGISTRY.items() if e.factory.__module__ == "nfdi.study.registry"]
    assert {"dnf", "dnn", "ct-exact", "dct-perturbed", "pd-g", "slotine-li-1ms"} <= set(ours)
    for name in ours:  # nfdi's own controllers (tests and guides register others)
        controller = arm.controller(name, seed=0)
        assert controller.law_version == law_version(name) is not None, name


def test_a_user_controller_without_law_version_is_unversioned():
    """A controller whose module defines no LAW_VERSION reports None (and records None)."""
    from nfdi.control import Controller

    class Mine(Controller):
        n, delta = 1, 0.01

        def reset(self, x0, xd0):
            pass

        def step(self, k, x, xd_k, xd_k1, qdd_k=None):
            return x[:1]

    assert Mine().law_version is None


def test_a_version_bump_changes_the_digests_of_that_law_only(monkeypatch):
    """A run's digest covers its controller's LAW_VERSION and the simulator's: a DNF bump
    changes the DNF runs' digests only, a simulator bump every run's."""
    from nfdi.control import dnf
    from nfdi.sim import closed_loop
    from nfdi.study import RunSpec

    runs = [RunSpec("two_link", name, scenario={"duration": 0.1}) for name in ("dnf", "pd-g")]
    before = [r.digest for r in runs]
    monkeypatch.setattr(dnf, "LAW_VERSION", dnf.LAW_VERSION + 1)
    after_dnf = [r.digest for r in runs]
    assert after_dnf[0] != before[0] and after_dnf[1] == before[1]
    monkeypatch.setattr(closed_loop, "LAW_VERSION", closed_loop.LAW_VERSION + 1)
    assert all(r.digest != d for r, d in zip(runs, after_dnf, strict=True))
