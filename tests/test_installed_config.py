"""A launch file gives each node its package's installed ``config/<name>.yaml`` first."""

from __future__ import annotations

from pathlib import Path

import pytest

from puma_bringup.graph import CONFIG_FILES, NodeSpec, installed_parameter_files


def _spec(name: str, package: str, executable: str) -> NodeSpec:
    return NodeSpec(name, package, executable, "module:Class")


@pytest.fixture
def prefix(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An install prefix with puma_sim (config/plant.yaml only) and puma_bringup registered."""
    index = tmp_path / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    for package in ("puma_sim", "puma_bringup"):
        (index / package).touch()
        (tmp_path / "share" / package).mkdir()
    (tmp_path / "share" / "puma_sim" / "config").mkdir()
    (tmp_path / "share" / "puma_sim" / "config" / "plant.yaml").write_text("plant: {}\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    return tmp_path


@pytest.mark.parametrize(("spec", "expected"), [
    (_spec("plant", "puma_sim", "puma_plant"), ["share/puma_sim/config/plant.yaml"]),
    (_spec("board", "puma_sim", "puma_board"), []),  # its package installed no board.yaml
    (_spec("recorder", "puma_bringup", "puma_recorder"), []),  # no parameters file
])
def test_a_node_gets_its_installed_parameters_file_where_its_package_has_one(
    prefix: Path, spec: NodeSpec, expected: list[str],
) -> None:
    assert installed_parameter_files(spec) == [str(prefix / e) for e in expected]


def test_every_config_file_named_is_shipped_by_its_package() -> None:
    src = Path(__file__).parents[1] / "ros_ws" / "src"
    packages = {"puma_plant": "puma_sim", "puma_board": "puma_sim", "puma_dsp": "puma_dsp",
                "puma_upper": "puma_upper"}
    for executable, name in CONFIG_FILES.items():
        assert (src / packages[executable] / "config" / f"{name}.yaml").exists(), executable
