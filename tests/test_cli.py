"""The CLI shell: every command is registered, usage errors and closed pipes stay one-liners."""

import subprocess
import sys
from pathlib import Path

from maapf_mj.cli import COMMANDS, build_parser, main


def _registered(parser) -> set[str]:
    return set(parser._subparsers._group_actions[0].choices)


def test_every_command_module_registers_exactly_its_commands():
    assert _registered(build_parser()) == set(COMMANDS)
    for command, module in COMMANDS.items():
        assert _registered(build_parser(command)) == {c for c, m in COMMANDS.items() if m == module}


def _loaded_after(argv: list[str], modules: tuple[str, ...]) -> list[str]:
    """Which of ``modules`` a fresh interpreter has imported after ``maapf ARGV``."""
    code = ("import contextlib, io, sys; from maapf_mj.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
            f"    main({argv!r})\n"
            f"print(sorted(m for m in {modules!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return eval(out.stdout)


def test_top_level_help_imports_no_command():
    heavy = ("numpy", "numba", "scipy", "scipy.stats", "mujoco", "rerun", "filterpy")
    assert _loaded_after(["--help"], heavy) == []
    assert _loaded_after([], heavy) == []  # the usage error


def _plan_loads(engine: str) -> list[str]:
    """What ``maapf plan sim/paper_static.toml --engine ENGINE`` leaves in ``sys.modules`` of a
    fresh interpreter, and how many signatures each A* kernel has loaded."""
    code = ("import contextlib, io, sys; from maapf_mj.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    main(['plan', 'sim/paper_static.toml', '--engine', {engine!r}])\n"
            "print(sorted(m for m in ('numba', 'scipy', 'mujoco', 'rerun', 'filterpy') if m in sys.modules))\n"
            "if 'numba' in sys.modules:\n"
            "    from maapf_mj.planning import kernels\n"
            "    print(len(kernels.search_states.signatures), len(kernels.search_nodes.signatures))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[1])
    return out.stdout.split()


def test_plan_of_a_small_map_loads_neither_numba_nor_scipy():
    assert _plan_loads("auto") == ["[]"]  # the default engine; the map has 441 nodes


def test_plan_with_numba_loads_only_its_kernel_and_no_simulator():
    assert _plan_loads("numba") == ["['numba',", "'scipy']", "1", "0"]  # numba imports scipy.linalg


def test_usage_error_is_one_line_and_exit_2(capsys):
    assert main(["plan"]) == 2
    err = capsys.readouterr().err
    assert err == ("maapf: error: the following arguments are required: SCENARIO "
                   "(see maapf plan --help)\n")


_BROKEN_PIPE = """
import argparse, sys
import maapf_mj.cli as cli

def func(args):
    sys.stdout.write("x" * 100)
    raise BrokenPipeError(32, "Broken pipe")

parser = argparse.ArgumentParser()
parser.set_defaults(func=func)
cli.build_parser = lambda command=None: parser
sys.exit(cli.main([]))
"""


def test_closed_stdout_ends_quietly():
    proc = subprocess.run([sys.executable, "-c", _BROKEN_PIPE], capture_output=True, text=True)
    assert (proc.returncode, proc.stderr) == (141, "")


_INTERRUPT_AT = """
import os, signal, sys, threading
import maapf_mj.cli as cli

build_parser = cli.build_parser

def timed_build_parser(command=None):  # inside main(), its handlers installed: start the clock
    threading.Timer(float(sys.argv[1]), os.kill, (os.getpid(), signal.SIGINT)).start()
    return build_parser(command)

cli.build_parser = timed_build_parser
sys.exit(cli.main(sys.argv[2:]))
"""


def test_an_interrupt_while_the_libraries_load_is_one_line_and_exit_130(tmp_path):
    """Ctrl-C at moments spread over start-up (imports of numba, mujoco, rerun; planning) and
    into the episode: at 0.1 m/s, with 400 s to get there, the episode lasts seconds of wall
    time, so the last interrupt cannot come after the run has ended (at the default speed the
    episode now ends about 0.4 s after the last delay)."""
    from conftest import SIM

    for delay in (0.0, 0.05, 0.15, 0.3, 0.6, 1.0):
        proc = subprocess.run(
            [sys.executable, "-c", _INTERRUPT_AT, str(delay), "run", str(SIM / "paper_table4.toml"),
             "--robot", "mujoco", "--speed", "0.1", "--duration", "400", "--no-rrd"],
            capture_output=True, text=True, cwd=tmp_path)
        assert (proc.returncode, proc.stderr, proc.stdout) == (130, "maapf: interrupted\n", ""), delay
