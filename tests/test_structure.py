"""The architecture's rules, checked: pure algorithms import neither MuJoCo nor rerun, the plant
registry loads MuJoCo only when asked for, each registry is defined once and its users agree."""

from __future__ import annotations

import ast
import subprocess
import sys
import typing
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO

PACKAGE = REPO / "maapf_mj"
PURE = ["planning", "prediction", "local", "control.py", "motion.py", "methods.py", "plant.py",
        "loop.py", "episode.py"]
"""Modules that must run without a simulator or a viewer."""


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports, at any depth (inside functions too), absolute names."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module)
    return out


def _files(*names: str) -> list[Path]:
    files = []
    for name in names:
        p = PACKAGE / name
        files += sorted(p.rglob("*.py")) if p.is_dir() else [p]
    return files


@pytest.mark.parametrize("path", _files(*PURE), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_pure_modules_import_neither_mujoco_nor_rerun(path):
    bad = {m for m in _imports(path)
           if m.split(".")[0] in ("mujoco", "rerun") or m.startswith(("maapf_mj.mujoco_sim",
                                                                         "maapf_mj.viz"))}
    assert not bad, f"{path.relative_to(PACKAGE)} imports {sorted(bad)}"


@pytest.mark.parametrize("path", _files("local"), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_local_does_not_import_the_scenario(path):
    assert "maapf_mj.scenario" not in _imports(path)


def test_mujoco_sim_is_imported_only_by_its_plant_and_the_commands_that_need_it():
    users = {str(p.relative_to(PACKAGE)) for p in _files(".")
             if "mujoco_sim" not in p.parts and any(m.startswith("maapf_mj.mujoco_sim")
                                                    for m in _imports(p))}
    assert all(u.startswith("commands/") for u in users), users  # plant.py names it as a string


def _fresh(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          cwd=REPO, env={"PYTHONPATH": str(REPO), "PATH": ""}).stdout.strip()


def test_the_point_plant_runs_without_loading_mujoco_or_rerun():
    out = _fresh(
        "import sys\n"
        "from maapf_mj.loop import run_episode\n"
        "from maapf_mj.scenario import parse_scenario\n"
        "s = run_episode(parse_scenario({'start': [0, 0], 'goal': [3, 0], "
        "'map': {'rows': 4, 'cols': 4}}), plant='point')\n"
        "print(s.outcome, 'mujoco' in sys.modules, 'rerun' in sys.modules)")
    assert out == "reached False False"


def test_the_method_and_plant_registries_load_no_algorithm():
    out = _fresh("import sys, maapf_mj.methods, maapf_mj.plant, maapf_mj.prediction.config\n"
                 "print(sorted(m for m in ('numpy', 'mujoco', 'rerun', 'maapf_mj.local') "
                 "if m in sys.modules))")
    assert out == "[]"


def test_predictor_names_models_and_colours_agree():
    from maapf_mj.prediction.config import PREDICTOR_NAMES, PredictionConfig
    from maapf_mj.prediction.registry import MODELS, PREDICTORS
    from maapf_mj.viz.style import PREDICTOR_COLORS

    assert tuple(MODELS) == PREDICTORS == PREDICTOR_NAMES == tuple(PREDICTOR_COLORS)
    assert PredictionConfig().predictor in PREDICTOR_NAMES
    assert len(set(PREDICTOR_COLORS.values())) == len(PREDICTOR_COLORS)


def test_plant_and_method_choices_are_the_registries():
    from maapf_mj.cli import build_parser
    from maapf_mj.methods import FIELD_KINDS, LOCAL_CONTROLLERS, METHODS
    from maapf_mj.plant import PLANTS

    def choices(command, option):
        sub = build_parser(command)._subparsers._group_actions[0].choices[command]
        return next(a.choices for a in sub._actions if option in a.option_strings)

    from maapf_mj.local.apf import FieldKind
    assert typing.get_args(FieldKind) == FIELD_KINDS
    for command in ("run", "bench"):
        assert tuple(choices(command, "--robot")) == tuple(PLANTS)
    assert tuple(choices("run", "--method")) == tuple(METHODS)
    assert all(m.local in LOCAL_CONTROLLERS for m in METHODS.values())


def test_every_motion_kind_is_a_scenario_motion():
    from maapf_mj import motion
    from maapf_mj.bench.crowd import replay_track

    classes = {cls for cls in vars(motion).values()
               if isinstance(cls, type) and cls.__module__ == motion.__name__
               and hasattr(cls, "position") and cls not in (motion.Mover, motion.Motion)}
    assert classes == set(motion.MOTION_KINDS.values())
    crowd = replay_track(np.array([0.0, 1.0]), np.array([[0.0, 0.0], [1.0, 0.0]]), 2.0)
    assert type(crowd) is motion.Replay  # the crowd suite's pedestrians are a schema motion


def test_every_citation_of_the_spec_names_a_section_it_has():
    import re

    spec = (REPO / "docs" / "spec.md").read_text(encoding="utf-8")
    sections = set(re.findall(r"^## (\d+)\.", spec, flags=re.M))
    cited = set()
    for path in [*PACKAGE.rglob("*.py"), *(REPO / "docs").glob("*.md"), *(REPO / "sim").glob("*.toml")]:
        text = path.read_text(encoding="utf-8")
        assert "MAAPF_SPEC" not in text or path.name == "spec.md", path  # not in the repository
        cited |= {(path.name, n) for n in re.findall(r"docs/spec\.md`*\s*§(\d+)", text)}
    assert cited and {n for _, n in cited} <= sections, cited
