"""The tuned-gains table as package data (nfdi.study.tuned_table) and the presets read from it."""

import json
from importlib.resources import files

import pytest

from nfdi.errors import ConfigError
from nfdi.study import tuned_table
from nfdi.study.presets import TUNED, TUNED_TABLE, presets_digest
from nfdi.study.setup import ArmSetup

#: presets_digest of the gain presets (rounded to 4 significant digits before they are hashed):
#: the two-link baselines' as at 1fc8a32, when the table was the Python literal TUNED of
#: presets.py (hand-tuned, unchanged since); the others as the safe-defaults rule and the
#: table of the final 8 × 4 search (nfdi/study/tuned_gains.json's sources 87ace86 and df4d087)
#: give them (docs/src/theory.md §9.2; two_link's dnf: DNFGains.tuned() with the after_clip
#: field).
MAIN_DIGESTS = {
    ("two_link", "dnf"): "ea67db55a3d1e525",
    ("two_link", "pd-g"): "278794ab347fb5fb",
    ("two_link", "slotine-li"): "16decb88caa372aa",
    ("two_link", "dnn"): "2d2cde5d87d37f57",
    ("ur5", "dnf"): "5a3d277a041aabb7",
    ("ur5", "ct-exact"): "812a86099f2533d9",
    ("ur5", "ct-perturbed"): "812a86099f2533d9",
    ("panda", "slotine-li"): "0b64da06e2b8c44f",
    ("so100", "dnf"): "474d657a680e6c18",
}


@pytest.fixture(scope="module")
def arms():
    return {"two_link": ArmSetup.paper(), "ur5": ArmSetup("ur5"), "panda": ArmSetup("panda"),
            "so100": ArmSetup("so100")}


#: DNFGains fields added since, at the values that run the law of then (issue 21's sector
#: margin): the digest of MAIN_DIGESTS is that of the presets without them.
ADDED_FIELDS = {"alpha_M_margin": 1.0}


def digest_without_added_fields(arm, controller):
    """presets_digest's hash of the presets with the fields of ADDED_FIELDS left out (each
    checked to be at its value of then)."""
    import hashlib
    import json

    from nfdi.sim.result import jsonable
    from nfdi.study.presets import gains_for

    doc = {k: (v.to_dict() if hasattr(v, "to_dict") else v)
           for k, v in gains_for(arm, controller).items()}
    gains = doc.get("gains", {})
    for field, value in ADDED_FIELDS.items():
        if field in gains:
            assert gains.pop(field) == value
    text = json.dumps(jsonable(doc, "gain presets", nan_to_none=True), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@pytest.mark.parametrize(("arm", "controller"), sorted(MAIN_DIGESTS))
def test_presets_digest_is_the_one_of_the_python_literal(arms, arm, controller):
    """The gain presets hash as pinned (a change of the rule or the table changes them, and
    saved runs are re-run): the hand-tuned two-link baselines as when the table was a literal;
    the DNF's once the DNFGains fields added since the pin are left out (at their values of
    then), the others' as presets_digest gives them today."""
    assert digest_without_added_fields(arms[arm], controller) == MAIN_DIGESTS[(arm, controller)]
    if controller != "dnf":
        assert presets_digest(arms[arm], controller) == MAIN_DIGESTS[(arm, controller)]


def test_shipped_table_names_its_provenance():
    """Every entry has a positive scale and cites a source with its command, commit and date."""
    assert TUNED_TABLE["format"] == tuned_table.FORMAT
    assert set(TUNED) == {"ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100", "two_link"}
    for ctrls in TUNED_TABLE["tuned"].values():
        for entry in ctrls.values():
            source = TUNED_TABLE["sources"][entry["source"]]
            assert entry["scale"] > 0
            assert source["command"].startswith("nfdi bench --retune")
            assert source["commit"] and len(source["date"]) == 10


def test_shipped_file_is_in_the_written_form():
    """The package file is what ``dumps`` writes (one entry per line): a re-tune's diff shows
    only the entries it changed."""
    text = files("nfdi.study").joinpath(tuned_table.PACKAGE_FILE).read_text(encoding="utf-8")
    assert tuned_table.dumps(json.loads(text)) == text
    assert len(text.splitlines()) > sum(len(c) for c in TUNED.values())


def test_merge_replaces_the_retuned_entries_only():
    """A re-tune of one (arm, controller) replaces that entry and cites the new search; the
    others keep theirs; a source no entry cites any more is dropped."""
    new = {"ur5": {"dnf": {"scale": 0.5, "score": 1e-3, "meets": True, "delta": 0.005}},
           "my_arm": {"pd-g": {"scale": 1.0, "score": None, "meets": False, "delta": 0.005}}}
    source = {"command": "nfdi bench --retune --arms ur5 my_arm", "commit": None,
              "date": "2027-01-01", "nfdi": "0.1.0"}
    merged = tuned_table.merge(TUNED_TABLE, new, source)
    entries = tuned_table.tuned_entries(merged)
    assert entries["ur5"]["dnf"]["scale"] == 0.5 and entries["my_arm"]["pd-g"]["score"] is None
    assert entries["ur5"]["dnn"] == TUNED["ur5"]["dnn"]
    assert merged["sources"][merged["tuned"]["ur5"]["dnf"]["source"]] == source
    dnn_source = TUNED_TABLE["sources"][TUNED_TABLE["tuned"]["ur5"]["dnn"]["source"]]
    assert merged["sources"][merged["tuned"]["ur5"]["dnn"]["source"]] == dnn_source
    everything = {a: dict(c) for a, c in TUNED.items()}
    assert tuned_table.merge(merged, everything, source)["sources"] == [source]
    assert list(merged["tuned"])[-1] == "my_arm"  # new arms follow the old ones


def test_a_table_of_another_format_is_refused(tmp_path):
    """A file that is not a table, or of another version, is a ConfigError naming it."""
    path = tmp_path / "t.json"
    path.write_text(json.dumps({**TUNED_TABLE, "version": 99}))
    with pytest.raises(ConfigError, match="t.json: tuned-gains table version 99"):
        tuned_table.load(path)
    path.write_text("{}")
    with pytest.raises(ConfigError, match="not a tuned-gains table"):
        tuned_table.load(path)
