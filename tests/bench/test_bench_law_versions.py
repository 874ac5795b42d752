"""A code-only change to a law, then a resumed bench: exactly that law's runs are re-run."""

import concurrent.futures as cf
import json

from nfdi import bench
from nfdi.control import dnf
from nfdi.sim import closed_loop


def _started(out):
    return {p.stem: json.loads(p.read_text())["started"] for p in (out / "runs").glob("*.json")}


def test_resumed_bench_reruns_the_runs_of_a_bumped_law(tmp_path, monkeypatch, capsys):
    """Bumping nfdi.control.dnf.LAW_VERSION (as a change of the DNF's code must) re-runs the
    2 DNF runs of a resumed suite and keeps the PD run, saying so; a simulator bump re-runs
    all 3. Records and Results carry the new versions."""
    specs = bench.plan(["two_link"], ["dnf", "pd-g"], ["nominal"], 2, tier="quick",
                       duration=0.4)
    assert sorted(s.controller for s in specs) == ["dnf", "dnf", "pd-g"]
    out = tmp_path / "b"

    def resume():
        with cf.ThreadPoolExecutor(1) as pool:
            rows = bench.run_bench(specs, out, executor=pool, progress=False)
        assert all(r["status"] == "completed" for r in rows)
        return capsys.readouterr().err

    resume()
    first = _started(out)
    assert "re-running" not in resume() and _started(out) == first  # nothing changed

    monkeypatch.setattr(dnf, "LAW_VERSION", dnf.LAW_VERSION + 1)
    err = resume()
    assert f"re-running 2 saved runs made by other code versions: dnf {dnf.LAW_VERSION - 1} → " \
           f"{dnf.LAW_VERSION} (2)" in err
    second = _started(out)
    rerun = sorted(k for k in first if second[k] != first[k])
    assert rerun == sorted(s.key for s in specs if s.controller == "dnf")
    record = json.loads(next((out / "runs").glob("*-dnf-*.json")).read_text())
    assert record["law_versions"] == {"controller": dnf.LAW_VERSION,
                                      "simulator": closed_loop.LAW_VERSION}

    monkeypatch.setattr(closed_loop, "LAW_VERSION", closed_loop.LAW_VERSION + 1)
    assert "re-running 3 saved runs" in resume()
    assert all(_started(out)[k] != second[k] for k in second)
    from nfdi.control.baselines import pd
    from nfdi.sim.result import Result

    result = Result.load(next((out / "runs").glob("*-pd-g-*.npz")))
    assert result.meta["law_versions"] == {"controller": pd.LAW_VERSION,
                                           "simulator": closed_loop.LAW_VERSION}
