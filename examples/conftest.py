"""pytest setup of the examples: a DDS domain of this process's own (as ``tests/`` has)."""

from puma_runtime.isolation import isolate


def pytest_configure() -> None:
    """Isolate DDS before the example tests import rclpy."""
    isolate(keep_domain=False)
