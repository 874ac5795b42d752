"""Helpers of the viz tests (a module name unique in the tests tree, unlike ``conftest``)."""

from __future__ import annotations

import numpy as np


def synthetic_result(robot, duration: float, delta: float = 0.02, *, diagnostics=None):
    """A Result with a sinusoidal q_d and a decaying error (no simulation)."""
    from nfdi.sim import Result

    t = np.arange(0.0, duration + 1e-9, delta)
    n = robot.n
    amp = np.linspace(0.6, 0.3, n)
    q_d = amp * np.sin(2 * np.pi * 0.25 * t[:, None] + np.arange(n))
    q = q_d + 0.4 * np.exp(-t[:, None] / 2.0) * np.cos(3 * t[:, None])
    k = len(t) - 1
    u = 10.0 * np.sin(t[:-1, None] + np.arange(n))
    return Result(t=t, q=q, qd=np.gradient(q, t, axis=0), q_d=q_d,
                  qd_d=np.gradient(q_d, t, axis=0), u=u, tau_dist=np.zeros((k, n)),
                  saturated=np.zeros(k, dtype=bool), step_time=np.full(k, 1e-4),
                  diagnostics=diagnostics or {},
                  meta={"plant": robot.source, "joint_names": list(robot.joint_names),
                        "controller_name": "synthetic"})


#: A tetrahedron's two faces as ASCII STL (a mesh the tests can write anywhere).
TET_STL = """solid tet
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 0.1 0
  vertex 0.2 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0.2 0 0
  vertex 0 0 0.05
 endloop
endfacet
endsolid tet
"""


def one_link_urdf(mesh: str, *, base_box: bool = False) -> str:
    """A one-joint URDF whose link is drawn by the mesh file ``mesh`` (and the base by a box)."""
    base = ('<link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>'
            '</link>' if base_box else '<link name="base"/>')
    return f"""<?xml version="1.0"?>
<robot name="one_link">
  {base}
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="5" effort="50"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="{mesh}"/></geometry></visual>
  </link>
</robot>
"""

