"""run_many: digests, executors, failed runs, resume after damage, output checks, locking."""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nfdi.errors import OutputError
from nfdi.sim.result import Result
from nfdi.study.runner import TIMING_FIELDS, RunSpec, run_many

ROOT = Path(__file__).resolve().parents[2]


def untimed(value):
    """A record without the fields that depend on the machine's speed."""
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in TIMING_FIELDS}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value


def study(duration: float = 0.3) -> list[RunSpec]:
    """20 short runs on the two-link arm: DNF and three baselines × 5 seeds."""
    return [RunSpec("two_link", c, seed=s, scenario={"duration": duration})
            for c in ("dnf", "ct-perturbed", "slotine-li", "pd") for s in range(5)]


def test_digest_covers_spec_plant_version_and_presets(monkeypatch):
    """Changing the plant, the nfdi version or a gain preset changes a run's digest."""
    import nfdi
    import nfdi.study.presets as presets

    spec = RunSpec("two_link", "pd-g", scenario={"duration": 1.0})
    base = spec.digest
    assert RunSpec("two_link", "pd-g", scenario={"duration": 1.0}).digest == base
    assert RunSpec("two_link", "pd-g", scenario={"duration": 1.0},
                   plant={"kind": "mujoco"}).digest != base
    assert RunSpec("two_link", "pd-g", scenario={"duration": 1.0},
                   plant={"kind": "mujoco", "armature": 0.1}).digest != RunSpec(
        "two_link", "pd-g", scenario={"duration": 1.0}, plant={"kind": "mujoco"}).digest
    assert RunSpec("two_link", "pd-g", scenario={"duration": 1.0},
                   plant={"kind": "pinocchio", "integrator": "rk4"}).digest == base
    assert RunSpec("two_link", "pd-g", scenario={"duration": 2.0}).digest != base
    monkeypatch.setattr(nfdi, "__version__", "9.9.9")
    assert spec.digest != base
    monkeypatch.undo()
    original = presets.gains_for
    monkeypatch.setattr(presets, "gains_for",
                        lambda arm, name: {"kp": 1.0} if name == "pd-g" else original(arm, name))
    assert spec.digest != base


def test_executors_give_identical_records():
    """Default process pool, a thread pool and a Dask LocalCluster: the same 20 records."""
    distributed = pytest.importorskip("distributed")
    specs = study()
    local = run_many(specs, workers=2, progress=False)
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        threads = run_many(specs, executor=pool, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dask = run_many(specs, executor=client.get_executor(), progress=False)
    assert len(local) == 20 and all(r["status"] == "completed" for r in local)
    assert [untimed(r) for r in threads] == [untimed(r) for r in local]
    assert [untimed(r) for r in dask] == [untimed(r) for r in local]


def test_a_failing_run_is_recorded_and_the_others_finish(tmp_path):
    """A controller that raises gives an "error" record; the rerun retries only that run."""
    from nfdi.study import register_controller

    calls = []

    @register_controller("test-broken")
    def broken(ctx):
        """Always fails (test)."""
        calls.append(1)
        raise RuntimeError("no torque today")

    specs = [RunSpec("two_link", "test-broken", scenario={"duration": 0.1}),
             RunSpec("two_link", "pd-g", scenario={"duration": 0.1})]
    with cf.ThreadPoolExecutor(1) as pool:
        first = run_many(specs, executor=pool, out=tmp_path, progress=False)
        assert [r["status"] for r in first] == ["error", "completed"]
        assert "RuntimeError: no torque today" in first[0]["error"]
        stamp = (tmp_path / "runs" / f"{specs[1].name}.json").stat().st_mtime_ns
        run_many(specs, executor=pool, out=tmp_path, progress=False)
    assert len(calls) == 2  # retried
    assert (tmp_path / "runs" / f"{specs[1].name}.json").stat().st_mtime_ns == stamp


def test_damaged_files_are_detected_and_only_those_runs_redone(tmp_path):
    """A record cut to 100 bytes and a truncated .npz: both runs redone, the third kept."""
    specs = study(0.2)[5:8]
    with cf.ThreadPoolExecutor(1) as pool:
        before = run_many(specs, executor=pool, out=tmp_path, progress=False)
    runs = tmp_path / "runs"
    cut_record, cut_npz, intact = (runs / f"{s.name}" for s in specs)
    text = cut_record.with_suffix(".json").read_text()
    cut_record.with_suffix(".json").write_text(text[:100])
    data = cut_npz.with_suffix(".npz").read_bytes()
    cut_npz.with_suffix(".npz").write_bytes(data[: len(data) // 2])
    stamp = intact.with_suffix(".json").stat().st_mtime_ns
    redone = []
    with cf.ThreadPoolExecutor(1) as pool:
        after = run_many(specs, executor=pool, out=tmp_path, progress=False,
                         on_record=lambda r: redone.append(r["key"]))
    assert intact.with_suffix(".json").stat().st_mtime_ns == stamp
    assert sorted(redone) == sorted([specs[2].name, specs[0].name, specs[1].name])
    assert [untimed(r) for r in after] == [untimed(r) for r in before]
    assert Result.load(cut_npz.with_suffix(".npz")).meta["study"]["key"] == specs[1].name
    leftovers = [p.name for p in runs.iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_bad_output_folder_is_one_error_before_any_run(tmp_path):
    """A file as ``out``: OutputError naming it, raised before any run (no runs/ folder)."""
    target = tmp_path / "taken"
    target.write_text("x")
    with pytest.raises(OutputError, match="is a file, not a folder"):
        run_many(study(), out=target, progress=False)
    with pytest.raises(OutputError, match="cannot create output folder"):
        run_many(study(), out=target / "sub", progress=False)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="root writes into read-only folders")
def test_read_only_output_folder_is_refused(tmp_path):
    """A read-only folder: OutputError before any run."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="cannot write in output folder"):
            run_many(study(), out=ro, progress=False)
    finally:
        ro.chmod(0o755)


@pytest.mark.parametrize("command", ["compare", "simulate", "reproduce"])
def test_cli_bad_out_is_one_line_exit_2(tmp_path, capsys, command):
    """``--out`` that is a file: exit 2 and one line, before any simulation."""
    from nfdi.cli import main

    target = tmp_path / "file.txt"
    target.write_text("x")
    t0 = time.perf_counter()
    assert main([command, "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "is a file, not a folder" in err
    assert time.perf_counter() - t0 < 30  # no 60-s experiment ran


#: Seconds a child study may take before the test gives up (each takes 1–20 s at a load of
#: 4–7 on 2 cores: ≥ 30× that); the lock holder holds as long, and is killed when done.
CHILD_TIMEOUT = 600

HOLD_LOCK = """
import sys, time
from nfdi.study.files import FolderLock
with FolderLock(sys.argv[1]):
    print("locked", flush=True)
    time.sleep(float(sys.argv[2]))
"""


def _python(*args: str, **kw) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    return subprocess.Popen([sys.executable, *args], cwd=ROOT, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


def test_second_study_on_a_locked_folder_refuses_then_runs(tmp_path):
    """While another process holds the folder, ``nfdi compare`` exits 2 with a message and
    writes nothing; once it is free, the same command completes (exit 0, files load)."""
    holder = _python("-c", HOLD_LOCK, str(tmp_path), str(CHILD_TIMEOUT))
    try:
        assert holder.stdout.readline().strip() == "locked"
        argv = ["-m", "nfdi", "compare", "--out", str(tmp_path), "--experiment", "1",
                "--controllers", "pd-g,ct-nominal", "--duration", "0.4", "--no-figures",
                "--workers", "1"]
        second = _python(*argv)
        _, err = second.communicate(timeout=CHILD_TIMEOUT)
        assert second.returncode == 2
        assert "another study (pid" in err and str(tmp_path) in err
        assert not (tmp_path / "runs").exists()
    finally:
        holder.kill()
        holder.wait()
    third = _python(*argv)
    third.communicate(timeout=CHILD_TIMEOUT)
    assert third.returncode == 0
    for path in (tmp_path / "runs").glob("*.json"):
        assert json.loads(path.read_text())["status"] == "completed"
        Result.load(path.with_suffix(".npz"))


def test_two_concurrent_studies_never_corrupt_the_folder(tmp_path):
    """Two ``nfdi compare`` started together on one folder: one refuses (exit 2) or waits
    its turn; every file left loads and every exit code matches what happened."""
    argv = ["-m", "nfdi", "compare", "--out", str(tmp_path), "--experiment", "1",
            "--controllers", "pd-g,ct-perturbed,dct-perturbed", "--seeds", "3",
            "--duration", "1", "--no-figures", "--workers", "1"]
    procs = [_python(*argv), _python(*argv)]
    outs = [p.communicate(timeout=CHILD_TIMEOUT) for p in procs]
    codes = sorted(p.returncode for p in procs)
    assert codes in ([0, 0], [0, 2])
    for p, (_, err) in zip(procs, outs, strict=True):
        if p.returncode == 2:
            assert "another study" in err
    records = sorted((tmp_path / "runs").glob("*.json"))
    assert len(records) == 7
    for path in records:
        assert json.loads(path.read_text())["status"] == "completed"
        Result.load(path.with_suffix(".npz"))
    doc = json.loads((tmp_path / "comparison.json").read_text())
    assert doc["runs_done"] == 7


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return False
    return state not in ("Z", "X")


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_pool_workers_exit_when_the_study_is_killed(tmp_path):
    """kill -9 of ``nfdi compare``: its pool workers are gone soon after (within 60 s)."""
    argv = ["-m", "nfdi", "compare", "--out", str(tmp_path), "--experiment", "1",
            "--controllers", "dnn-1ms,slotine-li-1ms", "--seeds", "1", "--no-figures",
            "--workers", "2"]
    study_proc = _python(*argv)
    try:
        deadline = time.monotonic() + CHILD_TIMEOUT
        workers: list[int] = []
        while len(workers) < 2 and time.monotonic() < deadline:
            time.sleep(0.3)
            workers = [c for c in _children(study_proc.pid) if _alive(c)]
        assert len(workers) >= 2, "the pool did not start"
        study_proc.kill()
        study_proc.wait()
        deadline = time.monotonic() + 60  # ~1 s idle; a margin for a load of 4–7
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(_alive(w) for w in workers)
    finally:
        study_proc.kill()


SIGINT_STUDY = ["-m", "nfdi", "compare", "--experiment", "1", "--controllers",
                "pd-g,ct-perturbed,dct-perturbed,slotine-li", "--seeds", "3", "--duration", "10",
                "--no-figures", "--workers", "1"]


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
def test_sigint_mid_study_then_rerun_gives_the_uninterrupted_records(tmp_path):
    """Ctrl-C after a few runs (exit 130), then the same command: every record equals an
    uninterrupted study's (timing fields aside)."""
    import signal

    cut, full = tmp_path / "cut", tmp_path / "full"
    proc = _python(*SIGINT_STUDY, "--out", str(cut))
    deadline = time.monotonic() + CHILD_TIMEOUT
    while len(list((cut / "runs").glob("*.json"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=CHILD_TIMEOUT)
    done = len(list((cut / "runs").glob("*.json")))
    assert proc.returncode == 130 and 2 <= done < 10
    rerun = _python(*SIGINT_STUDY, "--out", str(cut))
    reference = _python(*SIGINT_STUDY, "--out", str(full))
    for p in (rerun, reference):
        p.communicate(timeout=CHILD_TIMEOUT)
        assert p.returncode == 0
    for path in sorted((full / "runs").glob("*.json")):
        mine = json.loads((cut / "runs" / path.name).read_text())
        assert untimed(mine) == untimed(json.loads(path.read_text())), path.name


def test_progress_bar_shows_runs_and_failures(capsys):
    """The tqdm bar counts runs (and failures) on stderr."""
    with cf.ThreadPoolExecutor(1) as pool:
        run_many(study(0.1)[5:7], executor=pool, progress=True, desc="unit study")
    err = capsys.readouterr().err
    assert "unit study" in err and "2/2" in err and "failed=0" in err


def test_the_plant_of_a_spec_is_simulated():
    """``plant={"kind": "mujoco"}`` runs the arm in MuJoCo (the record says so)."""
    pytest.importorskip("mujoco")
    spec = RunSpec("two_link", "pd-g", scenario={"duration": 0.2}, plant={"kind": "mujoco"})
    with cf.ThreadPoolExecutor(1) as pool:
        (record,) = run_many([spec], executor=pool, progress=False)
    assert record["status"] == "completed", record.get("error")
    assert record["spec"]["plant"]["kind"] == "mujoco"
    from nfdi.study import ArmSetup

    direct = ArmSetup("two_link").simulate("pd-g", duration=0.2, plant={"kind": "mujoco"})
    assert direct.metrics().to_dict()["windows"] == record["metrics"]["windows"]


def test_spec_is_json_round_trip():
    """A spec survives JSON (the form workers receive) with the same digest."""
    spec = RunSpec("ur5", "dnf", seed=2, scenario={"duration": 1.0},
                   overrides={"gains": {"lam": 5.0}}, labels={"tag": "x"})
    again = RunSpec.from_dict(json.loads(json.dumps(spec.to_dict())), spec.key)
    assert again.digest == spec.digest and again == spec and hash(again) == hash(spec)


def test_overrides_refine_the_dnf_preset():
    """``{"gains": {"lam": 5.0}}`` changes Λ of the preset DNFGains and keeps the rest."""
    from nfdi.study import ArmSetup

    ctrl = ArmSetup("two_link").controller("dnf", gains={"lam": 5.0})
    assert ctrl.gains.lam == 5.0 and ctrl.gains.r0 == (0.091, 0.091)



def test_summaries_come_from_saved_results_without_re_running(tmp_path):
    """summarize= adds record["summary"]; on resume a record without one gets it from its
    saved Result (the run is not repeated: same wall time)."""
    specs = [RunSpec("two_link", "pd-g", scenario={"duration": 0.3})]
    with cf.ThreadPoolExecutor(1) as pool:
        first = run_many(specs, executor=pool, out=tmp_path, progress=False)[0]
        assert "summary" not in first

        def peak(result, record):
            return {"peak_error": float(abs(result.q - result.q_d).max()),
                    "key": record["key"]}

        again = run_many(specs, executor=pool, out=tmp_path, progress=False,
                         summarize=peak)[0]
    assert again["wall_time"] == first["wall_time"]
    assert again["summary"]["key"] == first["key"]
    assert 0.0 < again["summary"]["peak_error"] < 0.5
    saved = json.loads((tmp_path / "runs" / f"{first['key']}.json").read_text())
    assert saved["summary"] == again["summary"]
