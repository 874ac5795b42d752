"""The command line's names in Python: the shorthands, the references and plants by name.

``nfdi simulate --noise-q S --noise-v S --payload KG@T --reference paper --plant mujoco`` and
``arm.simulate(..., noise_q=S, noise_v=S, payload="KG@T", reference="paper",
plant="mujoco")`` are one thing (docs/src/cli.md, "Scenario field ↔ CLI flag").
:func:`named_reference` and :func:`named_plant` turn names into objects;
:func:`expand_shorthands` turns the keywords of
:data:`~nfdi.sim.scenario_keywords.ARM_SHORTHANDS` into the Scenario fields they set, with the
arm's number of joints and end-effector frame:

- ``noise_q=σ_q``, ``noise_v=σ_v`` (one value, or one per joint; rad and rad/s) →
  ``sensor_noise = (σ_q,1 … σ_q,n, σ_v,1 … σ_v,n)``;
- ``payload=KG``, ``payload=(KG, T)`` or ``payload="KG@T"`` → ``payload_changes =
  (PayloadChange(T, robot.end_effector_frame, point_mass=KG),)`` (T = 0 when not given).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nfdi._checks import as_vector
from nfdi.errors import ConfigError

__all__ = ["expand_shorthands", "named_plant", "named_reference", "payload_arg"]


def expand_shorthands(fields: dict[str, Any], robot: Any) -> dict[str, Any]:
    """``fields`` with ``noise_q``/``noise_v``/``payload`` replaced by the fields they set.

    Raises:
        ConfigError: a negative or non-finite noise, a bad payload, or a shorthand given
            together with the field it sets.
    """
    out = dict(fields)
    noise_q, noise_v = out.pop("noise_q", None), out.pop("noise_v", None)
    if noise_q is not None or noise_v is not None:
        _not_both(out, "sensor_noise", "noise_q/noise_v")
        out["sensor_noise"] = tuple(np.concatenate(
            [_noise(noise_q, robot.n, "noise_q"), _noise(noise_v, robot.n, "noise_v")]).tolist())
    payload = out.pop("payload", None)
    if payload is not None:
        from nfdi.sim.scenario import PayloadChange

        _not_both(out, "payload_changes", "payload")
        mass, time = payload_arg(payload)
        out["payload_changes"] = (PayloadChange(time, robot.end_effector_frame,
                                                point_mass=mass),)
    return out


def _not_both(fields: dict[str, Any], field: str, shorthand: str) -> None:
    if fields.get(field) not in (None, (), 0.0):
        raise ConfigError(f"{field} and {shorthand} both given; give one (the shorthand sets "
                          f"{field})")


def _noise(value: Any, n: int, name: str) -> np.ndarray:
    values = as_vector(0.0 if value is None else value, n, f"{name} (σ of the sensor noise)",
                       finite=True)
    if np.any(values < 0):
        raise ConfigError(f"{name} (σ of the sensor noise) must be ≥ 0, got {value!r}")
    return values


def payload_arg(value: Any) -> tuple[float, float]:
    """(mass in kg, time in s) of ``payload=``: KG, (KG, T) or the text ``"KG[@T]"``.

    Raises:
        ConfigError: not one of those, a mass ≤ 0 or a time < 0.
    """
    if isinstance(value, bool):
        pair: Any = (None, None)
    elif isinstance(value, str):
        mass_text, _, time_text = value.partition("@")
        pair = (mass_text, time_text or 0.0)
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        pair = value
    else:
        pair = (value, 0.0)
    try:
        mass, time = (float(v) for v in pair)
    except (TypeError, ValueError):
        raise ConfigError(f"payload must be KG, (KG, T) or 'KG@T' (e.g. 2.5@10), got "
                          f"{value!r}") from None
    if not (math.isfinite(mass) and mass > 0 and math.isfinite(time) and time >= 0):
        raise ConfigError(f"payload needs a mass > 0 kg and a time ≥ 0 s, got {value!r}")
    return mass, time


def named_reference(reference: Any, robot: Any) -> Any:
    """A Reference, or the one a name means (``--reference``'s names): ``"sine"`` → None
    (the arm's default sine), ``"paper"`` (two-joint arms), a ``.csv`` file
    (:class:`~nfdi.sim.tabulated.TabulatedReference`, checked against the arm).

    Raises:
        ConfigError: another name (``"minjerk"`` says how to build one), or a bad file.
    """
    if not isinstance(reference, str):
        return reference
    if reference == "sine":
        return None
    if reference == "paper":
        from nfdi.sim.reference import PaperReference

        if robot.n != 2:
            raise ConfigError(f"the paper's reference is for two-joint arms; "
                              f"'{robot.name}' has {robot.n} joints")
        return PaperReference()
    if reference.lower().endswith(".csv"):
        from nfdi.sim.tabulated import TabulatedReference

        return TabulatedReference.from_csv(reference, robot=robot)
    hint = (" (a minimum-jerk move needs its goal: "
            "nfdi.sim.MinimumJerkReference(start, goal, move_time))"
            if reference == "minjerk" else "")
    raise ConfigError(f"reference must be a Reference, 'sine', 'paper' or a .csv file; "
                      f"got {reference!r}{hint}")


def named_plant(plant: Any, robot: Any) -> Any:
    """The plant of ``plant=``: None → the Robot (Pinocchio); ``"pinocchio"``/``"mujoco"``
    (``--plant``), a :class:`~nfdi.sim.plant_spec.PlantSpec` or its dict → that plant;
    anything else (a plant) as it is.

    Raises:
        ConfigError: an unknown kind or integrator (PlantSpec's message).
    """
    if plant is None:
        return robot
    from nfdi.sim.plant import build_plant
    from nfdi.sim.plant_spec import PlantSpec

    if isinstance(plant, str):
        plant = PlantSpec(plant)
    elif isinstance(plant, dict):
        plant = PlantSpec.from_dict(dict(plant))
    return build_plant(plant, robot) if isinstance(plant, PlantSpec) else plant
