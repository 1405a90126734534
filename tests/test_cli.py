"""The CLI shell: every command is registered, usage errors and closed pipes stay one-liners."""

import subprocess
import sys

from maapf_mj.cli import COMMAND_MODULES, build_parser, main


def test_every_command_module_registers_its_commands():
    choices = build_parser()._subparsers._group_actions[0].choices
    assert {"plan", "planners", "movingai", "run", "scene", "bench", "predictors"} <= set(choices)
    assert len(COMMAND_MODULES) == len(set(COMMAND_MODULES))


def test_usage_error_is_one_line_and_exit_2(capsys):
    try:
        main(["plan"])
    except SystemExit as exc:
        assert exc.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("maapf plan: error: ")


_BROKEN_PIPE = """
import argparse, sys
import maapf_mj.cli as cli

def func(args):
    sys.stdout.write("x" * 100)
    raise BrokenPipeError(32, "Broken pipe")

parser = argparse.ArgumentParser()
parser.set_defaults(func=func)
cli.build_parser = lambda: parser
sys.exit(cli.main([]))
"""


def test_closed_stdout_ends_quietly():
    proc = subprocess.run([sys.executable, "-c", _BROKEN_PIPE], capture_output=True, text=True)
    assert (proc.returncode, proc.stderr) == (141, "")
