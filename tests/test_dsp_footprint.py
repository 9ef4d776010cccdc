"""A DSP process running a law with no design step loads no scipy.signal (≈ 70 MB, 0.5 s).

Issue: each node process ≤ 150 MB. Every design module imports ``scipy`` alone and reaches
``scipy.signal``/``linalg``/``optimize`` as attributes, which scipy loads on first use; so a PID
DSP (the default law) stays at rclpy + numpy. A fresh interpreter shows what a node imports.
"""

from __future__ import annotations

import subprocess
import sys

PROBE = """
import sys
import puma_dsp.nodes.dsp
from puma_dsp.build import joint_controller
for law in ("pd", "pid", "computed_torque"):
    joint_controller(2, law)
print(" ".join(m for m in ("scipy.signal", "scipy.linalg", "scipy.optimize", "scipy.stats")
               if m in sys.modules))
"""


def test_a_dsp_node_with_a_fixed_pid_imports_no_scipy_submodule() -> None:
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == ""
