"""``nfdi bench --retune`` writes the tuned-gains table in the package data's format."""

import json

from nfdi.cli import main
from nfdi.study import tuned_table
from nfdi.study.presets import TUNED_TABLE


def test_retune_writes_the_table_and_with_the_flag_the_package_data(tmp_path, monkeypatch):
    """OUT/tuned_gains.json is the shipped table with the new search in place of its entry
    (citing this command); --write-package-data writes the same file into the checkout."""
    from nfdi.bench import tuning

    checkout = tmp_path / "checkout"
    (checkout / "nfdi" / "study").mkdir(parents=True)
    monkeypatch.setattr(tuning, "source_checkout", lambda: checkout)  # not a git repository
    out = tmp_path / "tune"
    argv = ["bench", "--retune", "--arms", "two_link", "--controllers", "pd-g", "--out", str(out),
            "--write-package-data"]
    assert main(argv) == 0
    written = (out / tuned_table.PACKAGE_FILE).read_text()
    assert (checkout / "nfdi" / "study" / tuned_table.PACKAGE_FILE).read_text() == written
    table = tuned_table.load(out / tuned_table.PACKAGE_FILE)
    entry = table["tuned"]["two_link"]["pd-g"]
    source = table["sources"][entry["source"]]
    assert source["command"] == "nfdi bench --retune --arms two_link --controllers pd-g"
    assert source["commit"] is None and len(source["date"]) == 10  # no git checkout here
    search = json.loads((out / "tuning.jsonl").read_text().splitlines()[0])
    assert entry["scale"] == search["scale"] and entry["delta"] == 0.02
    assert entry["axis"] == search["axis"] and search["axis_name"] == "zeta"  # K_d = 2ζ m ω
    assert search["candidate_count"] == len(search["candidates"]) == 32
    assert len(search["candidate_values"]["zeta"]) == 4
    def others(entries):  # every entry but the one searched
        return {(a, c): e for a, ctrls in entries.items() for c, e in ctrls.items()
                if (a, c) != ("two_link", "pd-g")}

    old = tuned_table.tuned_entries(TUNED_TABLE)
    assert others(tuned_table.tuned_entries(table)) == others(old)
    assert len(others(old)) > 0


def test_write_package_data_needs_a_source_checkout(tmp_path, monkeypatch, capsys):
    """An installed nfdi refuses --write-package-data before any search, saying why."""
    from nfdi.bench import tuning

    monkeypatch.setattr(tuning, "source_checkout", lambda: None)
    argv = ["bench", "--retune", "--arms", "two_link", "--controllers", "pd-g", "--out",
            str(tmp_path / "t"), "--write-package-data"]
    assert main(argv) == 2
    assert "source checkout" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_retune_of_an_obs_controller_searches_its_estimate_bandwidth(tmp_path):
    """--controllers X+obs runs the estimate search on the encoder (8 candidates) and writes
    OUT/tuned_estimates.json in the tuned table's format; the gains table is not touched."""
    from nfdi.bench.tuning import CANDIDATES
    from nfdi.study.velocity_estimates import ESTIMATES_FILE

    out = tmp_path / "tune"
    argv = ["bench", "--retune", "--arms", "two_link", "--controllers", "pd-g+obs", "--out",
            str(out)]
    assert main(argv) == 0
    assert not (out / tuned_table.PACKAGE_FILE).exists()
    table = tuned_table.load(out / ESTIMATES_FILE)
    entry = table["tuned"]["two_link"]["pd-g+obs"]
    search = json.loads((out / "tuning_estimates.jsonl").read_text().splitlines()[0])
    assert [c["scale"] for c in search["candidates"]] == list(CANDIDATES)
    assert search["encoder"]["counts_per_rev"] == 2**16 and entry["scale"] == search["scale"]
