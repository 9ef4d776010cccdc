"""The Fast DDS profile that bounds the shared-memory port health check's wait and announces
each participant for the whole start-up of a graph.

Fast DDS 2.14 sleeps a third of the port creator's ``healthy_check_timeout_ms`` when a first
send finds an idle port's listener not yet re-verified, inside the sender's send lock (the
≈ 333 ms wall-clock stall at the default 1000 ms). ``isolate`` points
``FASTRTPS_DEFAULT_PROFILES_FILE`` at the shipped profile (150 ms, so 50 ms).
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from puma_runtime.isolation import FASTDDS_PROFILE, isolate

_NS = {"p": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


@pytest.fixture
def env(monkeypatch: pytest.MonkeyPatch) -> pytest.MonkeyPatch:
    """``isolate`` writes os.environ: every variable it touches is restored after the test."""
    monkeypatch.setenv("ROS_DOMAIN_ID", "7")  # kept: no domain is claimed
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"])
    monkeypatch.delenv("FASTRTPS_DEFAULT_PROFILES_FILE", raising=False)
    return monkeypatch


def test_isolate_points_fast_dds_at_the_shipped_profile_on_localhost(
    env: pytest.MonkeyPatch,
) -> None:
    isolate(keep_domain=True)
    assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_PROFILE)


def test_isolate_keeps_a_profile_the_user_chose(env: pytest.MonkeyPatch) -> None:
    env.setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/etc/my_fastdds.xml")
    isolate(keep_domain=True)
    assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/etc/my_fastdds.xml"


def test_a_graph_across_hosts_drops_the_profile_a_localhost_parent_set(
    env: pytest.MonkeyPatch,
) -> None:
    # The profile lists shared memory only; on SUBNET rmw adds no UDP transport of its own,
    # so a `puma run --discovery subnet` started from a test (LOCALHOST) must not inherit it.
    isolate(keep_domain=True)
    isolate(keep_domain=True, discovery="SUBNET")
    assert "FASTRTPS_DEFAULT_PROFILES_FILE" not in os.environ


def test_a_graph_across_hosts_keeps_a_profile_the_user_chose(env: pytest.MonkeyPatch) -> None:
    env.setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/etc/my_fastdds.xml")
    isolate(keep_domain=True, discovery="SUBNET")
    assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/etc/my_fastdds.xml"


def test_the_default_participant_profile_gives_its_ports_a_150_ms_health_check() -> None:
    root = ET.parse(FASTDDS_PROFILE).getroot()
    participant = root.find("p:participant[@is_default_profile='true']", _NS)
    assert participant is not None
    used = {e.text for e in participant.findall("p:rtps/p:userTransports/p:transport_id", _NS)}
    (shm,) = [
        d for d in root.findall("p:transport_descriptors/p:transport_descriptor", _NS)
        if d.findtext("p:transport_id", namespaces=_NS) in used
        and d.findtext("p:type", namespaces=_NS) == "SHM"
    ]
    assert shm.findtext("p:healthy_check_timeout_ms", namespaces=_NS) == "150"


def test_the_default_participant_profile_announces_it_30_times_at_start_up() -> None:
    # Fast DDS's 5 announcements 100 ms apart: node processes starting together on two cores
    # miss each other's and meet only at the next 3-s announcement.
    root = ET.parse(FASTDDS_PROFILE).getroot()
    initial = root.find("p:participant[@is_default_profile='true']/p:rtps/p:builtin/"
                        "p:discovery_config/p:initialAnnouncements", _NS)
    assert initial is not None
    assert initial.findtext("p:count", namespaces=_NS) == "30"
    assert initial.findtext("p:period/p:nanosec", namespaces=_NS) == "100000000"


# A node idles; its shared-memory listener threads (``dds.shm.<port>``) wake on their own only
# when their wait times out, every third of the port's health-check timeout: 50 ms with the
# profile (20 wake-ups a second), 333 ms without (3 a second). A port keeps the timeout of the
# process that created its segment (/dev/shm/fastrtps_port<port>), and a killed process can
# leave one behind for a later process to reuse, so only the ports whose segment this child
# created count. Prints the busiest one's wake-ups, or "none".
_IDLE_LISTENER = """
import glob, os, sys, time
from puma_runtime.isolation import isolate
isolate(keep_domain=False)
if sys.argv[1] == "defaults":
    del os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"]
started = time.time() - 1.0
import rclpy
rclpy.init()
node = rclpy.create_node("idle_listener")
time.sleep(1.0)
def created_here(port):
    return os.stat(f"/dev/shm/fastrtps_port{port}").st_ctime >= started
def wakeups():
    counts = {}
    for task in glob.glob("/proc/self/task/*"):
        with open(task + "/comm") as f:
            port = f.read().strip().removeprefix("dds.shm.")
        if port.isdigit() and created_here(port):
            with open(task + "/status") as f:
                counts[task] = next(int(l.split()[1]) for l in f if l.startswith("voluntary_ctxt"))
    return counts
before = wakeups()
time.sleep(2.0)
after = wakeups()
print(max((after[t] - before.get(t, 0) for t in after), default="none"))
node.destroy_node()
rclpy.shutdown()
"""


def _listener_wakeups(arm: str) -> int:
    """Run the idle node with the shipped profile (``profile``) or Fast DDS's ``defaults``."""
    env = {k: v for k, v in os.environ.items() if k != "FASTRTPS_DEFAULT_PROFILES_FILE"}
    out = subprocess.run(
        [sys.executable, "-c", _IDLE_LISTENER, arm], capture_output=True, text=True,
        timeout=60, env=env, check=True,
    )
    last = out.stdout.split()[-1]
    if last == "none":
        pytest.skip("each shared-memory port of the probe was a segment an earlier process left")
    return int(last)


@pytest.mark.ros
def test_fast_dds_applies_the_profile_to_its_ports_on_localhost() -> None:
    # rmw_fastrtps builds its own transports in LOCALHOST mode but keeps the profile's, first:
    # over 2 s the profile's ports time out ≈ 40 times, Fast DDS's default ones ≈ 6.
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    with_profile = _listener_wakeups("profile")
    without = _listener_wakeups("defaults")
    assert with_profile > 3 * without, (with_profile, without)
