"""Small controllers and plant wrappers shared by the nfdi.sim tests."""

from __future__ import annotations

import numpy as np

from nfdi.control.base import Controller


class ConstantController(Controller):
    """u(k) = a fixed torque (zero by default); records what it is given."""

    name = "constant"

    def __init__(self, n: int, delta: float = 0.02, torque=None):
        self.n, self.delta = n, delta
        self.torque = np.zeros(n) if torque is None else np.asarray(torque, dtype=float)
        self.seen: list[np.ndarray] = []
        self.saturation: list[bool] = []
        self.reset_args = None

    def reset(self, x0, xd0):
        self.reset_args = (x0.copy(), xd0.copy())

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        self.seen.append(x.copy())
        return self.torque.copy()

    def notify_saturation(self, saturated):
        self.saturation.append(saturated)


class StepIndexController(ConstantController):
    """u(k) = (k + 1) · [1, 2, …]: a different torque every period; diagnostics carry k."""

    name = "step-index"

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        self.k = k
        return (k + 1.0) * np.arange(1.0, self.n + 1.0)

    def diagnostics(self):
        return {"k": float(self.k), "vec": np.full((2, self.n), float(self.k))}


class PDController(Controller):
    """Gravity-compensated PD on the nominal robot: u = g(q) + Kp e + Kd ė."""

    name = "pd"

    def __init__(self, robot, kp=400.0, kd=40.0, delta=0.02):
        self.robot, self.n, self.delta, self.kp, self.kd = robot, robot.n, delta, kp, kd

    def reset(self, x0, xd0):
        pass

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        n = self.n
        q, v = x[:n], x[n:]
        return self.robot.gravity(q) + self.kp * (xd_k[:n] - q) + self.kd * (xd_k[n:] - v)


class RecordingPlant:
    """Delegates to a Robot and records every τ passed to ``aba`` (the plant input)."""

    def __init__(self, robot):
        self._robot = robot
        self.taus: list[np.ndarray] = []

    def __getattr__(self, name):
        return getattr(self._robot, name)

    def aba(self, q, v, tau):
        self.taus.append(np.array(tau))
        return self._robot.aba(q, v, tau)

    def with_payload(self, *args, **kwargs):
        return RecordingPlant(self._robot.with_payload(*args, **kwargs))
