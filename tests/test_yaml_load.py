"""``safe_load`` (libyaml's parser when PyYAML has it) reads as ``yaml.safe_load`` does."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from puma_msgs_py.yamlfmt import safe_load

SRC = Path(__file__).parents[1] / "ros_ws" / "src"
SHIPPED = sorted([*SRC.glob("*/*/data/**/*.yaml"), *SRC.glob("*/config/*.yaml")])


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(SRC)))
def test_every_shipped_data_file_reads_as_yaml_safe_load_reads_it(path: Path) -> None:
    text = path.read_text("utf-8")
    assert safe_load(text) == yaml.safe_load(text)


@pytest.mark.parametrize("text", [
    "a: 1e-3\nb: 1.0e+3\nc: .inf\nd: -.nan_is_a_string\n", "[yes, no, on, off, ~, '']\n",
    "k: {x: [1, 2, {y: z}]}\n", "0o17: 0x1f\n", "", "plain text\n",
])
def test_scalars_resolve_to_the_same_types(text: str) -> None:
    assert repr(safe_load(text)) == repr(yaml.safe_load(text))


@pytest.mark.parametrize("text", [
    "a: [1, 2\n", "a: b: c\n", "- a\nb: c\n", "!!python/name:os.system ''\n",
])
def test_bad_or_unsafe_yaml_raises_a_yaml_error(text: str) -> None:
    with pytest.raises(yaml.YAMLError):
        safe_load(text)
