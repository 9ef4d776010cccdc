"""The suite's DDS isolation is in force before any test runs."""

import os
import subprocess
import sys
from pathlib import Path


def test_each_test_process_is_on_a_localhost_dds_domain() -> None:
    # conftest.pytest_configure claimed a domain id in 1..100 under an exclusive flock.
    assert 1 <= int(os.environ["ROS_DOMAIN_ID"]) <= 100
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert os.environ["AMENT_PREFIX_PATH"]
    # Fast DDS publishes from the calling thread (no sender thread to wake per message).
    assert os.environ["RMW_FASTRTPS_PUBLICATION_MODE"] == "SYNCHRONOUS"


def test_a_concurrent_process_claims_a_different_domain() -> None:
    # While this process holds its lock, another process must skip our id.
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import conftest; "
        "print(conftest.claim_domain_id())"
    )
    tests_dir = str(Path(__file__).parent)
    out = subprocess.run(
        [sys.executable, "-c", code, tests_dir], capture_output=True, text=True, timeout=60,
        check=True,
    )
    assert int(out.stdout.strip()) != int(os.environ["ROS_DOMAIN_ID"])
