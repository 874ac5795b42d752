"""ArmSetup, the controller registry and the gain presets (nfdi.study)."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

import nfdi
from nfdi.errors import ConfigError, ShapeError
from nfdi.study import ArmSetup, available_controllers, build_controller, register_controller
from nfdi.study.presets import gains_for

ROOT = Path(__file__).resolve().parents[2]

COMPARE_NAMES = ("dnf", "dnn", "dnn-1ms", "ct-exact", "ct-nominal", "ct-perturbed", "dct-exact",
                 "dct-perturbed", "pd-g", "slotine-li", "slotine-li-1ms")


def _readme_program() -> str:
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    return next(b for b in blocks if "ArmSetup" in b)


def test_readme_four_line_program_runs_and_tracks():
    """The README's first program has ≤ 4 lines, runs as written and tracks UR5."""
    code = _readme_program()
    assert len(code.strip().splitlines()) <= 4
    out = io.StringIO()
    namespace: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), namespace)
    assert "Metrics: completed, 3 s, 6 joints" in out.getvalue()
    metrics = namespace["result"].metrics()
    assert metrics.rms.shape == (6,) and np.all(metrics.rms < 0.05)
    late = namespace["result"].metrics(windows={"late": (2.0, 3.0)}).window("late")
    assert np.all(late.max < 0.02)  # the initial 0.1 rad error is gone


@pytest.mark.parametrize("name", ["slotine-li", "ct-perturbed", "pd-g", "dnn"])
def test_baselines_by_name_on_ur5(name):
    """Every baseline of the README runs on UR5 from its name alone."""
    arm = ArmSetup("ur5")
    result = arm.simulate(name, duration=0.2)
    assert result.meta["status"] == "completed" and result.n == 6
    assert result.meta["controller"]["name"] == name


def test_defaults_come_from_the_robot():
    """δ 0.02 s for two joints and 0.005 s otherwise; x0 is 0.1 rad off the reference."""
    two, ur5 = ArmSetup("two_link"), ArmSetup("ur5")
    assert (two.delta, ur5.delta) == (0.02, 0.005)
    q_d, v_d, _ = ur5.reference(0.0)
    x0 = ur5.initial_state()
    assert np.allclose(x0[:6], np.clip(q_d + 0.1, ur5.robot.position_lower,
                                       ur5.robot.position_upper))
    assert np.allclose(x0[6:], v_d)
    scenario = ur5.scenario(1.0)
    assert scenario.delta == 0.005 and scenario.reference.n == 6
    with pytest.raises(ConfigError, match="two-joint arms"):
        ArmSetup("ur5", reference="paper")


def test_controllers_get_the_arms_presets():
    """ArmSetup's controllers carry nfdi.study.presets' gains: the paper's tuned DNF gains on
    the shipped arm at δ = 0.02 s, the gain rule's elsewhere."""
    from nfdi.control.gains import DNFGains

    paper, ur5 = ArmSetup("two_link"), ArmSetup("ur5")
    assert paper.controller("dnf").gains == DNFGains.tuned()
    assert ur5.controller("dnf").gains == gains_for(ur5, "dnf")["gains"] != DNFGains.tuned()
    kp = np.broadcast_to(gains_for(ur5, "pd-g")["kp"], (6,))
    assert np.allclose(ur5.controller("pd-g").kp, kp)
    assert np.allclose(ur5.controller("pd-g", kp=7.0).kp, 7.0)  # an override wins


def test_registry_has_compare_names_and_explicit_aliases():
    """All of compare's names, the CLI's short names, one line each; aliases are overrides."""
    names = available_controllers()
    assert set(COMPARE_NAMES) | {"ct", "pd"} <= set(names)
    assert all(isinstance(v, str) and v and "\n" not in v for v in names.values())
    arm = ArmSetup.paper()
    assert build_controller("dnn-1ms", arm).delta == 0.001
    assert build_controller("dnn", arm).delta == 0.02
    pd, pd_g = build_controller("pd", arm, seed=3), build_controller("pd-g", arm)
    q = np.array([0.3, -0.2])
    assert np.allclose(pd.model.gravity(q), arm.perturbed_robot(3).gravity(q))
    assert np.allclose(pd_g.model.gravity(q), arm.robot.gravity(q))
    with pytest.raises(ConfigError, match="controller must be one of .*; got 'nope'"):
        build_controller("nope", arm)
    with pytest.raises(ConfigError, match="takes no option"):
        build_controller("dnf", arm, kp=3.0)


def test_register_controller_runs_a_users_controller():
    """A controller registered in one function is simulated by name."""
    from nfdi.control.baselines import PDGravityController

    @register_controller("test-soft-pd")
    def soft_pd(ctx, kp=50.0):
        """PD + gravity with a soft K_p (test)."""
        return PDGravityController(ctx.arm.robot, ctx.delta, kp=kp, kd=5.0, name=ctx.name)

    assert available_controllers()["test-soft-pd"] == "PD + gravity with a soft K_p (test)."
    result = ArmSetup("two_link").simulate("test-soft-pd", duration=0.2, options={"kp": 80.0})
    assert result.meta["controller"]["kp"] == [80.0, 80.0]


def test_scenario_without_reference_says_what_to_pass():
    """Scenario() on a 6-joint arm: the error names the paper default and ArmSetup."""
    arm = ArmSetup("ur5")
    with pytest.raises(ShapeError, match=r"PaperReference.*ArmSetup\(robot\)\.scenario"):
        nfdi.simulate(arm.robot, arm.controller("pd-g"), nfdi.Scenario(duration=0.1,
                                                                       delta=0.005))


def test_result_metrics_is_typed_and_matches_the_dict():
    """Result.metrics(): per-joint arrays, NaN for missing figures, .to_dict() == the dict."""
    from nfdi.sim.metrics import metrics_record

    result = ArmSetup("two_link").simulate("pd-g", duration=0.4)
    m = result.metrics(windows={"early": (0.0, 0.2)})
    assert m.to_dict() == metrics_record(result, windows={"early": (0.0, 0.2)})
    assert m.rms.shape == (2,) and np.allclose(m.rms, m.to_dict()["windows"]["all"]["rms"])
    assert m.window("early").end == pytest.approx(0.2)
    assert np.isnan(m.recovery_time).all()  # no disturbance
    with pytest.raises(ConfigError, match="no window 'late'"):
        m.window("late")


def test_constant_inertia_arm_gets_the_dnf_and_it_tracks(constant_arm):
    """C ≡ 0 and D, g constant (round-off only): ArmSetup extracts the one-rule model, it
    certifies, and the DNF tracks — refused before (Christoffel check, then 9.8 % of the
    certificate's states outside round-off sectors)."""
    arm = ArmSetup(constant_arm, samples=256)
    assert arm.model.certificate.passed and arm.model.n_rules == 1
    late = {}
    for name in ("dnf", "pd-g"):
        result = arm.simulate(name, duration=2.0)
        assert result.meta["status"] == "completed"
        late[name] = result.metrics(windows={"late": (1.0, 2.0)}).window("late").max
    assert np.all(late["dnf"] < 2e-3)  # measured 2e-5, 5e-4 rad; the initial error is 0.1 rad
    assert np.all(late["dnf"] < late["pd-g"])


def test_model_cache_key_has_the_extractor_version(tmp_path, monkeypatch):
    """A cached model is found by the extractor's version too: a model that older code
    extracted (other premises, other bounds) is never handed back."""
    from nfdi.fuzzy import extract

    path = ArmSetup("two_link", model_cache=tmp_path)._cache_path()
    monkeypatch.setattr(extract, "EXTRACTION_VERSION", extract.EXTRACTION_VERSION + 1)
    assert ArmSetup("two_link", model_cache=tmp_path)._cache_path() != path
