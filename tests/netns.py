"""Two network namespaces joined by a veth pair: two "hosts" on a private link, for tests.

Needs ``ip`` (iproute2) and the right to create namespaces (root or CAP_SYS_ADMIN);
:func:`netns_available` says whether this machine allows it, so a test can skip with the
reason. The names carry the test process's id, so concurrent test processes never collide.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager

SUBNET = "10.77"


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=10)


def netns_available() -> str:
    """"" if namespaces can be made here, else why not (for ``pytest.skip``)."""
    if shutil.which("ip") is None:
        return "iproute2's ip is not installed"
    probe = f"puma-probe-{os.getpid()}"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True,
                          timeout=10, check=False)
    if made.returncode != 0:
        return f"ip netns add is not permitted here: {made.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True, timeout=10, check=False)
    return ""


def tx_bytes(namespace: str, device: str) -> int:
    """Bytes ``device`` of ``namespace`` has sent."""
    out = subprocess.run(["ip", "-n", namespace, "-s", "-j", "link", "show", device],
                         capture_output=True, text=True, timeout=10, check=True)
    return int(json.loads(out.stdout)[0]["stats64"]["tx"]["bytes"])


@contextmanager
def two_hosts() -> Iterator[tuple[str, str, str]]:
    """Namespaces (a, b) with 10.77.<pid % 250>.1 and .2 on a veth pair, multicast routed
    over it (DDS discovery), and a's end of the pair; torn down after."""
    tag = os.getpid() % 100000
    a, b = f"puma-a-{tag}", f"puma-b-{tag}"
    va, vb = f"pa{tag}", f"pb{tag}"
    net = f"{SUBNET}.{tag % 250}"
    _ip("netns", "add", a)
    try:
        _ip("netns", "add", b)
        try:
            _ip("link", "add", va, "type", "veth", "peer", "name", vb)
            for ns, dev, host in ((a, va, 1), (b, vb, 2)):
                _ip("link", "set", dev, "netns", ns)
                _ip("-n", ns, "addr", "add", f"{net}.{host}/24", "dev", dev)
                _ip("-n", ns, "link", "set", "lo", "up")
                _ip("-n", ns, "link", "set", dev, "up")
                _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)
            yield a, b, va
        finally:
            subprocess.run(["ip", "netns", "del", b], capture_output=True, timeout=10,
                           check=False)
    finally:
        subprocess.run(["ip", "netns", "del", a], capture_output=True, timeout=10, check=False)


__all__ = ["netns_available", "two_hosts", "tx_bytes"]
