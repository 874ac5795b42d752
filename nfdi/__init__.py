"""nfdi — neuro-fuzzy dynamic-inversion (DNF) adaptive control for serial robot arms.

From a URDF to an exact Takagi–Sugeno model, the DNF controller of Sun, Li, Li & Liu
(IEEE TIE 54(3), 2007), baselines, a closed-loop simulator, figures and offline 3-D snapshots.
"""

from __future__ import annotations

__version__ = "0.1.0"

from nfdi.robot import Robot

__all__ = ["Robot", "__version__"]
