"""The graph split across two "hosts": plant and board on one, the DSPs, upper level and
recorder on the other, joined by a private link (two network namespaces and a veth pair).

DDS's default discovery (``--discovery subnet``, multicast) finds the nodes over the link;
Fast DDS is held to UDP (``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``) so the loop's messages really
cross it instead of taking shared memory (the namespaces share /dev/shm). In simulated time
the split graph still reproduces the offline loop exactly.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from netns import netns_available, two_hosts, tx_bytes
from puma_analysis.recording import read_run
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions

pytestmark = pytest.mark.ros

PUMA = str(Path(sys.executable).with_name("puma"))
WHY_NOT = netns_available()


@pytest.mark.skipif(bool(WHY_NOT), reason=WHY_NOT or "")
def test_the_graph_split_across_two_hosts_runs_the_standard_scenario_exactly(
    tmp_path: Path,
) -> None:
    env = {**os.environ, "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}
    record = tmp_path / "split.mcap"
    # Each side's own timeout comes well before pytest's (120 s), so that a run which cannot
    # start ends with puma run's sentence naming what each node waits for.
    common = ["run", "--discovery", "subnet", "--json", "--timeout", "60"]
    with two_hosts() as (host_a, host_b, link):
        arm = subprocess.Popen(
            ["ip", "netns", "exec", host_a, PUMA, *common, "--nodes", "plant,board"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env,
        )
        try:
            controllers = subprocess.run(
                ["ip", "netns", "exec", host_b, PUMA, *common, "--record", str(record),
                 "--nodes", "dsp1,dsp2,dsp3,upper,recorder"],
                capture_output=True, text=True, timeout=100, env=env, check=False,
            )
            arm_out, _ = arm.communicate(timeout=30)  # it started with the other side
        finally:
            arm.kill()
        sent = tx_bytes(host_a, link)
    assert controllers.returncode == 0, (controllers.stdout[-2000:], controllers.stderr[-2000:])
    assert arm.returncode == 0, arm_out
    assert json.loads(arm_out)["outcome"] == "finished"
    # 1201 steps × (3 sensor samples + /joint_states + /clock ...) crossed the link.
    assert sent > 1_000_000
    offline = run_offline(RunOptions())
    np.testing.assert_allclose(read_run(record).q, offline.q, rtol=0.0, atol=1e-9)
