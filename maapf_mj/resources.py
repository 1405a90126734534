"""The files the package ships: the robot model (``assets/``) and the scenarios (``sim/``).

One copy lives in git, at the repository's top level; a wheel carries them inside the package
(``maapf_mj/assets``, ``maapf_mj/sim``: ``pyproject.toml`` maps the top-level folders there).
:func:`resource_dir` finds whichever is present: the installed package's data, else the checkout's
folder beside the package (a source tree on ``PYTHONPATH`` or an editable install).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Literal

SCENARIO_SUFFIX = ".toml"


def resource_dir(name: Literal["assets", "sim"]) -> Path:
    """The directory of the shipped ``assets`` or ``sim`` files."""
    installed = resources.files("maapf_mj") / name
    if installed.is_dir():
        return Path(str(installed))
    return Path(__file__).resolve().parents[1] / name


def shipped_scenarios() -> tuple[str, ...]:
    """The names of the scenarios shipped in ``sim/`` (``maapf run NAME`` finds them)."""
    return tuple(sorted(p.stem for p in resource_dir("sim").glob(f"*{SCENARIO_SUFFIX}")))
