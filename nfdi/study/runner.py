"""One runner for every study: many runs fanned out to any executor, none ever lost.

    from nfdi.study.runner import RunSpec, run_many
    specs = [RunSpec("ur5", "dnf", seed=s, scenario={"duration": 3.0}) for s in range(4)]
    records = run_many(specs, out="study")          # a local process pool

    import distributed                              # pip install ".[dask]"
    client = distributed.Client("tcp://host:8786")
    records = run_many(specs, executor=client.get_executor(), out="study")

A :class:`RunSpec` is a small JSON description of one run (robot by name or URDF path,
ArmSetup options, controller name + overrides, scenario fields, seed, plant). Its
:attr:`~RunSpec.digest` also covers the robot's fingerprint, the plant, the nfdi version, the
gain presets and the versions of the code that makes the run — the controller's law and the
simulator (their ``LAW_VERSION``, :mod:`nfdi.study.versions`) —, so a run made with other
settings or by another version of a law is never silently reused: a resumed study re-runs
it, and says how many it re-runs because their versions differ.

Workers rebuild the arm from the spec (one :class:`~nfdi.study.setup.ArmSetup`, hence one
sector model and one ``pin.Data``, per worker *thread*), simulate, and *return* the record and
the Result; only the calling process writes ``out/`` (``runs/<key>.json`` and
``runs/<key>.npz``, each atomically: Ctrl-C, ``kill -9`` or a crashed worker lose only the
unfinished runs). With ``resume``, a run is skipped only when its record *and* its Result load
and carry the spec's digest; a truncated file is detected and that run redone. One study at a
time writes a folder (:class:`~nfdi.study.files.FolderLock`). A run that raises is recorded
as ``"error"`` with its message (and retried by the next resume) and does not stop the
others. Pool workers exit when the process that started them dies.
"""

from __future__ import annotations

import collections
import concurrent.futures as cf
import datetime as _dt
import hashlib
import json
import os
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nfdi.errors import ConfigError, DivergenceError
from nfdi.study.versions import expected_law_versions, version_change

__all__ = ["TIMING_FIELDS", "RunSpec", "build_run", "default_executor", "run_many", "run_spec"]

#: Record fields that depend on the machine's speed (everything else is reproducible).
TIMING_FIELDS = ("wall_time", "started", "step_time")
_PARENT_CHECK_S = 0.5


@dataclass(frozen=True, eq=False)
class RunSpec:
    """One run of a study (JSON-serialisable; equal specs have equal :attr:`digest`).

    Attributes:
        robot: ``"two_link"``, an example-robot-data name or a URDF path.
        controller: a registered controller name (:func:`~nfdi.study.available_controllers`).
        seed: prior / perturbation seed (``None``: the arm's).
        scenario: keywords of :meth:`ArmSetup.scenario` (``duration``, ``experiment``, ...).
        overrides: keyword overrides of the controller's factory (JSON values; a dict for a
            ``gains`` object replaces some of the preset's fields).
        arm: keywords of :class:`~nfdi.study.setup.ArmSetup` (``{"paper": True}``:
            :meth:`ArmSetup.paper`).
        plant: the simulated plant, :class:`~nfdi.sim.plant_spec.PlantSpec` fields
            (``{"kind": "pinocchio"}`` by default, ``{"kind": "mujoco", ...}``).
        labels: extra fields copied into the record (e.g. ``{"experiment": 1}``).
        key: the run's file name (default: controller, seed and a digest prefix).
    """

    robot: str
    controller: str
    seed: int | None = None
    scenario: Mapping[str, Any] = field(default_factory=dict)
    overrides: Mapping[str, Any] = field(default_factory=dict)
    arm: Mapping[str, Any] = field(default_factory=dict)
    plant: Mapping[str, Any] = field(default_factory=lambda: {"kind": "pinocchio"})
    labels: Mapping[str, Any] = field(default_factory=dict)
    key: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (everything but the key)."""
        from nfdi._checks import jsonable

        return jsonable({"robot": self.robot, "controller": self.controller, "seed": self.seed,
                         "scenario": dict(self.scenario), "overrides": dict(self.overrides),
                         "arm": dict(self.arm), "plant": dict(self.plant),
                         "labels": dict(self.labels)}, f"run spec {self.key!r}")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], key: str = "") -> RunSpec:
        """Rebuild from :meth:`to_dict`."""
        return cls(key=key, **data)

    @property
    def name(self) -> str:
        """The key, or ``<controller>[-s<seed>]-<digest prefix>``."""
        if self.key:
            return self.key
        seed = "" if self.seed is None else f"-s{self.seed}"
        return f"{self.controller}{seed}-{_sha(self.to_dict())[:8]}"

    @property
    def digest(self) -> str:
        """SHA-256 of the spec, the robot's fingerprint, the plant, nfdi's version, the
        controller's gain presets, its velocity estimate's tuned bandwidth scale and the law
        versions of its controller and of the simulator (what a saved run must match to be
        reused)."""
        return _sha(_hashed_fields(self))

    def __hash__(self) -> int:
        return hash(self.digest)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, RunSpec) and (self.name, self.digest) == (other.name,
                                                                           other.digest)


def _sha(doc: Any) -> str:
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _hashed_fields(spec: RunSpec) -> dict[str, Any]:
    from nfdi import __version__
    from nfdi._checks import jsonable
    from nfdi.sim.plant_spec import PlantSpec
    from nfdi.study.presets import arm_key
    from nfdi.study.registry import preset_keywords
    from nfdi.study.velocity_estimates import estimate_scale

    arm = _parent_arm(spec)
    doc = spec.to_dict()
    doc["arm"].pop("model_cache", None)  # where models are kept does not change a run
    doc["plant"] = PlantSpec.from_dict(dict(spec.plant)).to_dict()  # defaults spelled out
    presets = {k: (v.to_dict() if hasattr(v, "to_dict") else v)
               for k, v in preset_keywords(spec.controller, arm).items()}
    return {"spec": doc, "robot_fingerprint": arm.robot.fingerprint,
            "nfdi_version": __version__,
            "presets": jsonable(presets, "gain presets", nan_to_none=True),
            "estimate_scale": estimate_scale(arm_key(arm.robot), spec.controller),
            "law_versions": expected_law_versions(spec.controller)}


# ---------------------------------------------------------------------- arms, per thread
_PARENT_ARMS: dict[str, Any] = {}
_LOCAL = threading.local()


def _arm_key(spec: RunSpec) -> str:
    return json.dumps({"robot": spec.robot, "arm": dict(spec.arm)}, sort_keys=True)


def _build_arm(spec: RunSpec) -> Any:
    from nfdi.study.setup import ArmSetup, load_robot

    options = dict(spec.arm)
    if options.pop("paper", False):
        if spec.robot != "two_link":
            raise ConfigError(f"arm option paper=True is for robot 'two_link', not "
                              f"{spec.robot!r}")
        return ArmSetup.paper(**options)
    return ArmSetup(load_robot(spec.robot), **options)


def _parent_arm(spec: RunSpec) -> Any:
    """The calling process's ArmSetup of a spec (robot and presets only: no extraction)."""
    key = _arm_key(spec)
    if key not in _PARENT_ARMS:
        _PARENT_ARMS[key] = _build_arm(spec)
    return _PARENT_ARMS[key]


def _thread_arm(spec: RunSpec) -> Any:
    """This thread's ArmSetup of a spec: a Robot owns one ``pin.Data`` and its fast paths
    return Pinocchio's buffers, so threads never share one."""
    arms = getattr(_LOCAL, "arms", None)
    if arms is None:
        arms = _LOCAL.arms = {}
    key = _arm_key(spec)
    if key not in arms:
        arms[key] = _build_arm(spec)
    return arms[key]


# ---------------------------------------------------------------------- one run (worker)
def _plant(arm: Any, plant: Mapping[str, Any]) -> Any:
    """The plant of a spec (:class:`~nfdi.sim.plant_spec.PlantSpec` options) for the arm."""
    from nfdi.sim.plant import build_plant
    from nfdi.sim.plant_spec import PlantSpec

    return build_plant(PlantSpec.from_dict(dict(plant)), arm.robot)


def build_run(spec: RunSpec, key: str = "") -> tuple[Any, Any, Any, Any]:
    """(arm, scenario, controller, plant) of a spec, as a worker builds them (this thread's
    ArmSetup; the scenario's name is ``key``)."""
    from nfdi.study.registry import controller_delta

    arm = _thread_arm(spec)
    delta = controller_delta(spec.controller, arm, dict(spec.overrides))
    fields = {"delta": delta, "seed": 0 if spec.seed is None else spec.seed,
              "name": key or spec.name, **dict(spec.scenario)}
    scenario = arm.scenario(fields.pop("duration", None), **fields)
    controller = arm.controller(spec.controller, seed=spec.seed, scenario=scenario,
                                **dict(spec.overrides))
    return arm, scenario, controller, _plant(arm, spec.plant)


def run_spec(spec_doc: Mapping[str, Any], key: str, digest: str) -> dict[str, Any]:
    """Run one spec (in a worker): ``{"record": {...}, "result": Result | None}``.

    Never raises for a failed run: a diverged loop gives ``status`` ``"diverged"`` (the
    partial Result and ``diverged_at``), any other exception ``"error"`` with its message.
    """
    from nfdi import __version__
    from nfdi._checks import jsonable
    from nfdi.sim.closed_loop import simulate

    spec = RunSpec.from_dict(spec_doc, key)
    record: dict[str, Any] = {**dict(spec.labels), "key": key, "controller": spec.controller,
                              "seed": spec.seed, "digest": digest, "spec": spec.to_dict(),
                              "nfdi_version": __version__,
                              "law_versions": expected_law_versions(spec.controller),
                              "started": _dt.datetime.now(_dt.timezone.utc).isoformat()}
    t0 = time.perf_counter()
    result = None
    try:
        _, scenario, controller, plant = build_run(spec, key)
        record["delta"] = scenario.delta
        record["config"] = jsonable(controller.config(), "controller config", nan_to_none=True)
        try:
            result = simulate(plant, controller, scenario, progress=False)
            record["status"] = "completed"
        except DivergenceError as exc:
            result = exc.partial_result
            record["status"] = "diverged"
            record["diverged_at"] = None if exc.step is None else exc.step * scenario.delta
            record["error"] = str(exc)
        if result is not None:
            result.meta["study"] = {"key": key, "digest": digest}
            record["metrics"] = result.metrics(scenario).to_dict()
    except Exception as exc:  # a broken run must not stop the study
        record["status"] = "error"
        record["error"] = f"{type(exc).__name__}: {exc}"
        record["traceback"] = traceback.format_exc(limit=5)
        result = None
    record["wall_time"] = time.perf_counter() - t0
    return {"record": jsonable(record, f"run record {key}", nan_to_none=True), "result": result}


# ---------------------------------------------------------------------- executors
def _exit_with_parent(parent: int) -> None:
    """Pool initializer: one BLAS thread, and a daemon thread that exits the worker when its
    parent (the pid that made the pool: a worker reparented before this runs exits too) dies."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1, user_api="blas")  # the pool's processes are the parallelism

    def watch() -> None:
        while True:
            time.sleep(_PARENT_CHECK_S)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="nfdi-parent-watch", daemon=True).start()


def default_executor(workers: int | None = None) -> cf.ProcessPoolExecutor:
    """A local process pool of ``workers`` (default ``os.cpu_count()``) processes, each with
    one BLAS thread, that exit when the calling process dies (even by ``kill -9``)."""
    count = int(workers or os.cpu_count() or 1)
    if count < 1:
        raise ConfigError(f"workers must be ≥ 1, got {workers}")
    return cf.ProcessPoolExecutor(max_workers=count, initializer=_exit_with_parent,
                                  initargs=(os.getpid(),))


# ---------------------------------------------------------------------- files
def _paths(out: Path, key: str) -> tuple[Path, Path]:
    return out / "runs" / f"{key}.json", out / "runs" / f"{key}.npz"


def _finished(out: Path, key: str, digest: str) -> dict[str, Any] | None:
    """``{"record", "result"}`` of a saved run when both load and match ``digest``."""
    from nfdi.sim.result import Result

    rec_path, npz_path = _paths(out, key)
    try:
        record = json.loads(rec_path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("digest") != digest:
        return None
    if record.get("status") not in ("completed", "diverged"):
        return None  # failed runs are retried
    try:
        result = Result.load(npz_path)
    except Exception:  # truncated or corrupt archive: any error of zipfile/zlib/numpy
        return None
    study = result.meta.get("study", {})
    if study.get("digest") != digest or study.get("key") != key:
        return None
    return {"record": record, "result": result}


def _write(out: Path, key: str, outcome: dict[str, Any], record_only: bool = False) -> None:
    """Write a finished run: the Result first, then its record (which marks it done)."""
    from nfdi.study.files import atomic_save, atomic_write_text

    rec_path, npz_path = _paths(out, key)
    if outcome.get("result") is not None and not record_only:
        atomic_save(npz_path, outcome["result"].save)
    atomic_write_text(rec_path, json.dumps(outcome["record"], indent=1))


# ---------------------------------------------------------------------- driver
def _check_keys(specs: list[RunSpec]) -> list[str]:
    keys = [s.name for s in specs]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ConfigError(f"run keys must be unique; repeated: {dup}")
    bad = [k for k in keys if not k or "/" in k or k.startswith(".")]
    if bad:
        raise ConfigError(f"run keys must be plain file names; got {bad}")
    return keys


@dataclass
class _Study:
    """What one :func:`run_many` call writes, shows and calls back."""

    out: Path | None
    resume: bool
    progress: bool | None
    on_record: Callable[[dict[str, Any]], None] | None
    summarize: Callable[[Any, dict[str, Any]], dict[str, Any]] | None
    desc: str

    def summarized(self, outcome: dict[str, Any]) -> bool:
        """Add ``record["summary"]`` from the Result; whether the record changed."""
        record, result = outcome["record"], outcome.get("result")
        if self.summarize is None or result is None or "summary" in record:
            return False
        from nfdi._checks import jsonable

        record["summary"] = jsonable(self.summarize(result, record),
                                     f"summary of run {record.get('key')}", nan_to_none=True)
        return True

    def emit(self, record: dict[str, Any]) -> None:
        if self.on_record is not None:
            self.on_record(record)


def run_many(
    specs: Iterable[RunSpec],
    *,
    executor: cf.Executor | None = None,
    out: str | Path | None = None,
    resume: bool = True,
    progress: bool | None = True,
    workers: int | None = None,
    wait: bool = False,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    summarize: Callable[[Any, dict[str, Any]], dict[str, Any]] | None = None,
    desc: str = "nfdi study",
) -> list[dict[str, Any]]:
    """Run every spec and return their records, in the order of ``specs``.

    Args:
        specs: the runs (:class:`RunSpec`; keys unique).
        executor: any ``concurrent.futures.Executor`` (a Dask ``Client.get_executor()``
            works); default :func:`default_executor` (``workers`` processes), shut down at
            the end.
        out: output folder (``runs/<key>.json`` + ``.npz``); ``None``: keep nothing on disk.
        resume: skip the runs whose record and Result in ``out`` load and match.
        progress: a tqdm bar with runs done / failed and the ETA (``None``: when stderr is
            a terminal).
        workers: processes of the default pool (default ``os.cpu_count()``).
        wait: when another study holds ``out``, wait for it instead of refusing.
        on_record: called in this process with each record as it is written (and with the
            resumed ones first).
        summarize: ``summarize(result, record) -> dict``, called in this process on each
            finished run's Result; its answer is kept as ``record["summary"]`` (a resumed
            record without one gets it from its saved Result, nothing is re-run).
        desc: the progress bar's label.

    Raises:
        OutputError: ``out`` is not a writable folder, or another study writes to it.
        ConfigError: repeated or unusable keys.

    Examples:
        >>> import concurrent.futures as cf
        >>> from nfdi.study import RunSpec, run_many
        >>> specs = [RunSpec("two_link", name, scenario={"duration": 0.2})
        ...          for name in ("pd-g", "ct-exact")]
        >>> with cf.ThreadPoolExecutor(2) as pool:
        ...     records = run_many(specs, executor=pool, progress=False)
        >>> [(r["controller"], r["status"]) for r in records]
        [('pd-g', 'completed'), ('ct-exact', 'completed')]
    """
    from nfdi.study.files import FolderLock, prepare_out_dir

    specs = list(specs)
    keys = _check_keys(specs)
    folder = None if out is None else prepare_out_dir(out)
    study = _Study(folder, resume, progress, on_record, summarize, desc)
    if folder is None:
        return _run(specs, keys, study, executor, workers)
    (folder / "runs").mkdir(exist_ok=True)
    with FolderLock(folder, wait=wait):
        return _run(specs, keys, study, executor, workers)


def _resumed(specs: list[RunSpec], keys: list[str], digests: list[str],
             study: _Study) -> dict[str, dict[str, Any]]:
    """The records of the runs already finished in ``study.out`` (summarized if asked); says
    how many saved runs are re-run because the code versions that made them differ."""
    records: dict[str, dict[str, Any]] = {}
    if study.out is None or not study.resume:
        return records
    stale: list[str] = []
    for spec, key, digest in zip(specs, keys, digests, strict=True):
        done = _finished(study.out, key, digest)
        if done is None:
            stale += _version_change(study.out, key, spec.controller)
            continue
        if study.summarized(done):
            _write(study.out, key, done, record_only=True)
        records[key] = done["record"]
        study.emit(done["record"])
    if stale:
        counts = collections.Counter(stale)
        print(f"{study.desc}: re-running {len(stale)} saved runs made by other code versions: "
              + ", ".join(f"{what} ({n})" for what, n in counts.items()), file=sys.stderr)
    return records


def _version_change(out: Path, key: str, controller: str) -> list[str]:
    """``[what changed]`` when the finished run saved under ``key`` was made by other law or
    simulator versions than the current ones, else ``[]``."""
    try:
        record = json.loads(_paths(out, key)[0].read_text())
    except (OSError, ValueError):
        return []
    change = version_change(record, controller)
    return [] if change is None else [change]


def _run(specs: list[RunSpec], keys: list[str], study: _Study, executor: cf.Executor | None,
         workers: int | None) -> list[dict[str, Any]]:
    digests = [s.digest for s in specs]
    records = _resumed(specs, keys, digests, study)
    todo = [i for i, k in enumerate(keys) if k not in records]
    bar = _progress_bar(len(specs), len(records), study.progress, study.desc)
    own = executor is None and bool(todo)
    pool = default_executor(workers) if own else executor
    futures: dict[cf.Future, int] = {}
    try:
        futures = {pool.submit(run_spec, specs[i].to_dict(), keys[i], digests[i]): i
                   for i in todo}
        failed = 0
        for fut in cf.as_completed(futures):
            i = futures[fut]
            outcome = _outcome(fut, specs[i], keys[i], digests[i])
            study.summarized(outcome)
            if study.out is not None:
                _write(study.out, keys[i], outcome)
            records[keys[i]] = outcome["record"]
            failed += outcome["record"]["status"] == "error"
            study.emit(outcome["record"])
            if bar is not None:
                bar.set_postfix(failed=failed, refresh=False)
                bar.update(1)
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    return [records[k] for k in keys]


def _outcome(fut: cf.Future, spec: RunSpec, key: str, digest: str) -> dict[str, Any]:
    """The worker's answer, or an error record when the worker itself failed."""
    try:
        return fut.result()
    except Exception as exc:  # a worker that died or could not unpickle the run
        record = {**dict(spec.labels), "key": key, "controller": spec.controller,
                  "seed": spec.seed, "digest": digest, "spec": spec.to_dict(),
                  "status": "error", "error": f"{type(exc).__name__}: {exc}"}
        return {"record": record, "result": None}


def _progress_bar(total: int, done: int, progress: bool | None, desc: str) -> Any:
    show = sys.stderr.isatty() if progress is None else progress
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, desc=desc, unit="run")
