"""rosdep itself reads the packages' dependency keys and resolves ours (rosdep/servo_rigs.yaml).

A ROS 2 user installs the packages' dependencies with ``rosdep install --from-paths ros_ws/src``.
These tests run the real rosdep (PyPI) on the real package.xml files, with a sources list naming only
our key file: the ROS rosdep database lives on GitHub, which these machines cannot reach, so the
upstream keys are checked against the list read off that database (tests/test_package_metadata.py).
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from tests.test_package_metadata import OUR_KEYS_FILE, ROOT, UPSTREAM_KEYS

ROSDEP = Path(sys.executable).with_name("rosdep")
PLATFORMS = ("ubuntu:noble", "debian:bookworm")  # ROS 2 Jazzy's Tier 1 Ubuntu, and this project's Debian
ROS_PACKAGE_KEYS = {"ament_index_python", "builtin_interfaces", "diagnostic_msgs", "geometry_msgs", "launch",
                    "launch_ros", "launch_xml", "pinocchio", "rcl_interfaces", "rclpy", "rmw_dds_common",
                    "rosgraph_msgs", "rosidl_runtime_py", "sensor_msgs", "std_msgs", "trajectory_msgs"}
OUR_KEYS = yaml.safe_load(OUR_KEYS_FILE.read_text())


@pytest.fixture(scope="module")
def rosdep_env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """An environment whose rosdep knows our key file only, its cache updated once."""
    root = tmp_path_factory.mktemp("rosdep")
    (root / "sources").mkdir()
    (root / "sources" / "50-servo-rigs.list").write_text(f"yaml {OUR_KEYS_FILE.as_uri()}\n")
    (root / "index.yaml").write_text("type: index\nversion: 4\ndistributions: {}\n")  # no distro to fetch
    env = {**os.environ, "ROSDEP_SOURCE_PATH": str(root / "sources"), "ROS_HOME": str(root / "home"),
           "ROSDISTRO_INDEX_URL": (root / "index.yaml").as_uri(), "ROS_PYTHON_VERSION": "3"}
    update = subprocess.run([str(ROSDEP), "update"], env=env, capture_output=True, text=True, timeout=120)
    assert update.returncode == 0, update.stdout + update.stderr
    yield env


def rosdep(env: dict[str, str], *args: str) -> str:
    result = subprocess.run([str(ROSDEP), *args], env=env, capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert result.returncode == 0, f"rosdep {' '.join(args)}:\n{result.stdout}{result.stderr}"
    return result.stdout


def test_every_key_rosdep_reads_from_the_packages_is_a_ros_package_an_upstream_key_or_ours(
        rosdep_env: dict[str, str]) -> None:
    keys = set(rosdep(rosdep_env, "keys", "--from-paths", "ros_ws/src", "--ignore-src").split())
    assert keys, "rosdep found no keys in ros_ws/src"
    unknown = keys - ROS_PACKAGE_KEYS - UPSTREAM_KEYS - set(OUR_KEYS)
    assert not unknown, f"keys neither ROS packages, upstream nor in {OUR_KEYS_FILE.name}: {sorted(unknown)}"
    assert set(OUR_KEYS) <= keys, f"keys defined but not used: {sorted(set(OUR_KEYS) - keys)}"


@pytest.mark.parametrize("platform", PLATFORMS)
def test_rosdep_resolves_each_of_our_keys_to_its_pip_package(rosdep_env: dict[str, str], platform: str) -> None:
    for key, rule in OUR_KEYS.items():
        lines = rosdep(rosdep_env, "resolve", key, f"--os={platform}").split()
        assert lines == ["#pip", *rule[platform.split(":")[0]]["pip"]["packages"]], (key, lines)
