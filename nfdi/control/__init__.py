"""Controllers with one interface (:class:`~nfdi.control.base.Controller`).

- :class:`~nfdi.control.dnf.DNFController` — the paper's DNF adaptive controller (docs/src/theory.md
  §3–§6) with :class:`~nfdi.control.gains.DNFGains`;
- :mod:`nfdi.control.baselines` — the paper's DNN controller (Ge–Lee–Harris), computed
  torque, PD + gravity, Slotine–Li;
- :mod:`nfdi.control.velocity_estimate` — a model-based velocity estimate in front of any
  controller, on its own model (:mod:`nfdi.control.own_model`; docs/src/theory.md §9.9).
- :mod:`nfdi.control.latency_predictor` — a state predictor in front of any controller told
  its loop latency, on its own model (:mod:`nfdi.control.own_model`; docs/src/theory.md §9.10).
"""

from nfdi.control.base import Controller
from nfdi.control.dnf import DNFController
from nfdi.control.gains import DNFGains

__all__ = ["Controller", "DNFController", "DNFGains"]
