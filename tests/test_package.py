"""The Python package builds, imports and reports the workspace version."""

import pathlib
import re

import interplay


def test_native_module_version_matches_workspace():
    cargo = (pathlib.Path(__file__).parents[1] / "Cargo.toml").read_text()
    match = re.search(r'^\[workspace\.package\][^\[]*?^version = "([^"]+)"', cargo, re.M | re.S)
    assert match, "workspace version not found"
    assert interplay.__version__ == match.group(1)
    assert interplay.version() == match.group(1)
