"""An installed package runs: a wheel built from the source tree holds the robot model and the
scenarios, and, installed into a fresh virtual environment outside the checkout, ``maapf run``
and ``maapf scene`` work from there (the shipped files found through ``importlib.resources``)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

from conftest import REPO, SIM
from maapf_mj.resources import resource_dir, shipped_scenarios
from maapf_mj.scenario import load_scenario


def test_the_package_list_is_every_package_of_the_source_tree():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {".".join(p.relative_to(REPO).parent.parts) for p in (REPO / "maapf_mj").rglob("__init__.py")}
    assert set(config["packages"]) == found | set(config["package-dir"])
    assert {k: v for k, v in config["package-dir"].items()} == {"maapf_mj.assets": "assets",
                                                                  "maapf_mj.sim": "sim"}


def test_a_checkout_reads_its_top_level_folders_and_bare_names_are_shipped_scenarios():
    assert resource_dir("sim") == SIM and resource_dir("assets") == REPO / "assets"
    assert shipped_scenarios() == ("paper_static", "paper_table3", "paper_table4")
    assert load_scenario("paper_table4").source == SIM / "paper_table4.toml"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A fresh venv (system site-packages for the dependencies, the wheel installed --no-deps)."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "maapf_mj", "assets", "sim"):
        copy = shutil.copytree if (REPO / name).is_dir() else shutil.copy2
        copy(REPO / name, src / name, **({"ignore": shutil.ignore_patterns("__pycache__")}
                                          if (REPO / name).is_dir() else {}))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run([*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp / "dist"),
                    str(src)], check=True, capture_output=True)
    [wheel] = (tmp / "dist").glob("maapf_mj-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip",
                    str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([*pip, "--python", str(py), "install", "--no-deps", "--no-index", str(wheel)],
                   check=True, capture_output=True)
    return wheel, venv, tmp / "work"


def _maapf(venv: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    cwd.mkdir(exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MAAPF_DATA")}
    return subprocess.run([str(venv / "bin" / "maapf"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_the_wheel_holds_the_robot_model_and_the_scenarios(installed):
    wheel = installed[0]
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"maapf_mj/assets/robot.xml", "maapf_mj/assets/scene.xml",
            *(f"maapf_mj/sim/{n}.toml" for n in shipped_scenarios())} <= names


@pytest.mark.slow
def test_the_installed_package_runs_and_exports_a_scene_outside_the_checkout(installed):
    _, venv, work = installed
    where = subprocess.run([str(venv / "bin" / "python"), "-c",
                            "import maapf_mj; print(maapf_mj.__file__)"], cwd=work.parent,
                           capture_output=True, text=True, check=True, env={"PATH": ""})
    assert where.stdout.startswith(str(venv))  # the wheel's copy, not the checkout
    run = _maapf(venv, work, "run", "--no-rrd", "--duration", "5", "--json")
    assert run.returncode == 0, run.stderr
    assert '"scenario": "paper_table4"' in run.stdout and '"robot": "mujoco"' in run.stdout
    scene = _maapf(venv, work, "scene", "paper_table3", "--out", "scene.xml")
    assert scene.returncode == 0, scene.stderr
    assert (work / "scene.xml").is_file() and (work / "scene.terrain.bin").is_file()
    assert 'robot/' in (work / "scene.xml").read_text()
