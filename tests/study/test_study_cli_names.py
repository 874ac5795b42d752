"""ArmSetup and nfdi.simulate take what the command line takes (strings, the CLI's names), and
refuse a wrong argument with a ConfigError that names the fix."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import nfdi
from nfdi.errors import (
    ConfigError,
    DivergenceError,
    DivergenceWarning,
    MissingLimitError,
    NfdiWarning,
    NotSerialChainError,
    StateBoxWarning,
)
from nfdi.study import ArmSetup

NO_VELOCITY_LIMIT_URDF = (
    '<?xml version="1.0"?><robot name="no_velocity"><link name="base"/>'
    '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
    '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="0"/></joint>'
    '<link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" '
    'ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link></robot>')


@pytest.fixture(scope="module")
def arm():
    """The shipped two-link arm, set up once."""
    from nfdi.robot import Robot

    return ArmSetup(Robot.two_link())


def test_plant_and_reference_take_the_clis_strings(arm):
    """plant="mujoco" and reference="paper" / "sine" / a CSV file, as --plant, --reference."""
    pytest.importorskip("mujoco")
    result = arm.simulate("pd-g", 0.04, plant="mujoco")
    assert result.meta["status"] == "completed"
    assert result.meta["plant_engine"]["kind"] == "mujoco"
    paper = arm.simulate("pd-g", 0.04, reference="paper")
    from nfdi.sim.reference import PaperReference

    assert np.allclose(paper.q_d[0], PaperReference()(0.0)[0])
    assert np.allclose(arm.simulate("pd-g", 0.04, reference="sine").q_d,
                       arm.simulate("pd-g", 0.04).q_d)
    with pytest.raises(ConfigError, match="'sine', 'paper' or a .csv file.*MinimumJerk"):
        arm.simulate("pd-g", 0.04, reference="minjerk")


def test_reference_csv_file(arm, tmp_path):
    """reference="move.csv" reads the file as --reference move.csv does."""
    csv = tmp_path / "move.csv"
    t = np.linspace(0.0, 0.2, 11)
    csv.write_text("t,q1,q2\n" + "".join(f"{v},{0.1 * v},{-0.1 * v}\n" for v in t))
    result = arm.simulate("pd-g", 0.2, reference=str(csv))
    assert result.q_d[-1] == pytest.approx([0.02, -0.02], abs=1e-9)


def test_nfdi_simulate_with_a_name_or_a_duration_says_what_to_call():
    """nfdi.simulate(robot, "dnf", 1.0) is a ConfigError pointing to ArmSetup.simulate."""
    robot = nfdi.Robot.two_link()
    with pytest.raises(ConfigError, match=r"takes a Controller object, got 'dnf'.*"
                       r"ArmSetup\(robot\)\.simulate\('dnf', duration\)"):
        nfdi.simulate(robot, "dnf", 1.0)
    controller = ArmSetup(robot).controller("pd-g")
    with pytest.raises(ConfigError, match="takes a Scenario, got 1.0"):
        nfdi.simulate(robot, controller, 1.0)


def test_wrong_controller_option_lists_the_valid_ones(arm):
    """options={"Kp": 5} for pd-g: ConfigError "did you mean 'kp'", listing its options."""
    with pytest.raises(ConfigError, match=r"'pd-g' takes no option \['Kp'\] \(did you mean "
                       r"'kp'\?\); its options: model, velocity_estimate, latency, "
                       r"latency_model, kp, kd, delta"):
        arm.simulate("pd-g", 0.04, options={"Kp": 5})
    with pytest.raises(ConfigError, match="its options: .*gamma_D"):
        arm.controller("dnn", gamma=1.0)


@pytest.mark.parametrize("seed", [1.5, "a", -1, True])
def test_seeds_are_integers(arm, seed):
    """ArmSetup(seed=), arm.simulate(seed=) and arm.controller(seed=): an integer ≥ 0."""
    with pytest.raises(ConfigError, match="seed must be an integer ≥ 0"):
        ArmSetup(arm.robot, seed=seed)
    with pytest.raises(ConfigError, match="seed must be an integer ≥ 0"):
        arm.simulate("pd", 0.04, seed=seed)
    with pytest.raises(ConfigError, match="seed must be an integer ≥ 0"):
        arm.controller("pd", seed=seed)


def test_a_wrong_scenario_keyword_lists_the_fields():
    """Scenario(noise=…) and arm.scenario(noise=…): the fields, the aliases, did you mean."""
    with pytest.raises(ConfigError, match=r"Scenario has no field 'noise' \(did you mean "
                       r"sensor_noise\?\); its fields are: duration, .*measurement_latency, "
                       r"joint_friction, encoder, seed, name, record_every, soft_start, "
                       r"effort_limit; aliases: latency \(measurement_latency\), "
                       r"measurement_delay \(measurement_latency in control periods\)"):
        nfdi.Scenario(duration=1.0, noise=0.1)
    with pytest.raises(ConfigError, match="needs the arm: ArmSetup"):
        nfdi.Scenario(duration=1.0, noise_q=0.1)
    with pytest.raises(ConfigError, match=r"no field 'noise_qq' \(did you mean noise_q"):
        ArmSetup("two_link").scenario(1.0, noise_qq=0.1)
    with pytest.raises(ConfigError, match="measurement_latency is given twice"):
        nfdi.Scenario(duration=1.0, delay_steps=1, measurement_delay=2)


def test_the_clis_shorthands_are_python_keywords(arm):
    """noise_q/noise_v/payload in Python are --noise-q/--noise-v/--payload."""
    scenario = arm.scenario(1.0, noise_q=1e-3, noise_v=(1e-2, 2e-2), payload="1.5@0.4")
    assert scenario.sensor_noise == (1e-3, 1e-3, 1e-2, 2e-2)
    (change,) = scenario.payload_changes
    assert (change.time, change.link, change.point_mass) == (0.4, arm.robot.end_effector_frame,
                                                            1.5)
    assert arm.scenario(1.0, payload=2.0).payload_changes[0].time == 0.0
    with pytest.raises(ConfigError, match="sensor_noise and noise_q/noise_v both given"):
        arm.scenario(1.0, noise_q=1e-3, sensor_noise=0.1)
    with pytest.raises(ConfigError, match="payload must be KG"):
        arm.scenario(1.0, payload="abc")


def test_delta_on_simulate_retimes_the_controller(arm):
    """arm.simulate(..., delta=0.01) runs controller and scenario at 10 ms (one extraction
    for every δ); a Controller built at another δ is a clear error."""
    result = arm.simulate("dnf", 0.1, delta=0.01)
    assert result.meta["status"] == "completed" and result.t[1] == pytest.approx(0.01)
    assert result.meta["controller"]["delta"] == pytest.approx(0.01)
    assert arm.at_delta(0.005)._models is arm._models  # the one extraction, re-timed
    controller = arm.controller("pd-g")
    with pytest.raises(ConfigError, match=r"runs at δ = 0.02 s; delta=0.01 asks for another"):
        arm.simulate(controller, 0.1, delta=0.01)


def test_a_diverged_run_is_returned_with_a_warning_or_raised(arm):
    """on_divergence="return" (default): a loop over controllers goes on; "raise" raises."""
    statuses = {}
    with pytest.warns(DivergenceWarning, match="pd-g on 'two_link': closed loop diverged"):
        for name, options in (("pd-g", {"kp": 1e4}), ("ct", {})):
            result = arm.simulate(name, 0.5, options=options, saturate=False)
            statuses[name] = result.meta["status"]
    assert statuses == {"pd-g": "diverged", "ct": "completed"}
    with pytest.raises(DivergenceError):
        arm.simulate("pd-g", 0.5, options={"kp": 1e4}, saturate=False, on_divergence="raise")
    with pytest.raises(ConfigError, match="on_divergence must be one of return, raise"):
        arm.simulate("pd-g", 0.1, on_divergence="ignore")


def test_dir_nfdi_shows_only_the_api():
    """dir(nfdi): the public names and subpackages, not the module's helpers."""
    names = dir(nfdi)
    assert {"ArmSetup", "simulate", "Scenario", "sim", "viz"} <= set(names)
    assert not {"Any", "annotations", "importlib"} & set(names)


def test_missing_velocity_limit_names_armsetups_keyword():
    """MissingLimitError from an ArmSetup names velocity_limit= and --velocity-limit."""
    from nfdi.robot import Robot

    arm = ArmSetup(Robot.from_urdf_string(NO_VELOCITY_LIMIT_URDF))
    with pytest.raises(MissingLimitError, match=r"ArmSetup\(robot, velocity_limit=3.0\) "
                       r"\(nfdi simulate --velocity-limit 3\)"):
        arm.box  # noqa: B018


def test_unusable_example_robots_are_named_up_front():
    """anymal is a floating-base quadruped (not an inertia error with a long path), and is
    not among the suggestions; with locked_joints it is loaded as asked."""
    from nfdi.robot import Robot

    with pytest.raises(NotSerialChainError, match="'anymal' is a floating-base quadruped: nfdi "
                       "needs a fixed-base serial arm") as info:
        Robot.from_example("anymal")
    assert "site-packages" not in str(info.value)
    assert "anymal," not in str(info.value).split("can use:")[1]


def test_state_box_warning_is_a_runtime_and_an_nfdi_warning():
    """The DNF's out-of-box notice keeps RuntimeWarning filters working and carries its data."""
    w = StateBoxWarning("m", step=1, joint="joint1", quantity="velocity", value=-20.58,
                        bounds=(-20.0, 20.0))
    assert isinstance(w, RuntimeWarning) and isinstance(w, NfdiWarning)
    assert (w.step, w.joint, w.bounds) == (1, "joint1", (-20.0, 20.0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.warn(w, stacklevel=1)
    assert caught[0].category is StateBoxWarning and caught[0].message.value == -20.58
