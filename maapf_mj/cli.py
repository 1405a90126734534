"""The ``maapf`` command line: parse, load, call the library, print. Nothing else lives here.

Each sub-command lives in a module of :mod:`maapf_mj.commands` with a ``register(subparsers)``
function that adds its parser(s) and sets ``func`` to a callable ``func(args) -> int``; add a
new one to :data:`COMMANDS` and its line of `maapf --help` to :data:`maapf_mj.commands.SUMMARIES`.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
from collections.abc import Sequence

from maapf_mj import __version__
from maapf_mj.commands import SUMMARIES
from maapf_mj.errors import MaapfError

COMMANDS: dict[str, str] = {
    "plan": "plan",
    "planners": "plan",
    "movingai": "movingai",
    "run": "run",
    "scene": "scene",
    "bench": "bench",
    "predictors": "predictors",
    "figures": "figures",
    "recover": "recover",
}
"""Sub-command → the module of :mod:`maapf_mj.commands` that registers it, in ``--help`` order.
Only the module of the command being run is imported, so ``maapf plan`` does not load MuJoCo,
rerun or the predictors, and ``maapf --help`` none (:data:`maapf_mj.commands.SUMMARIES`)."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and exit code 2, with the
    same ``maapf: error:`` prefix as every other error (and the sub-command's help named)."""

    def error(self, message: str) -> None:  # noqa: D102 - argparse API
        self.exit(2, f"maapf: error: {message} (see {self.prog} --help)\n")


DESCRIPTION = """\
MAAPF path planning (Lv, Fan, Sun 2024): improved A* on a 3D terrain grid, trajectory
prediction of moving obstacles, a local map and an improved potential field, run closed
loop on a point robot or a MuJoCo differential-drive robot, every run logged to rerun."""
EPILOG = """examples:
  maapf run                                  the paper's Table 4 scenario, MuJoCo robot, maapf+
  maapf run sim/paper_table3.toml --robot point --plot run.png --video run.mp4
  maapf planners sim/paper_static.toml --plot planners.png   Table 2 and Fig. 5
  maapf predictors --synthetic --out figures/                 Figs. 2-3
  maapf bench random --n 20 --out bench_out/                  seeded suites, every method
  maapf figures --out docs/figures                            every figure the docs embed

Run `maapf COMMAND --help` for a command's options; docs/ has one page per part."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of ``command``'s module when it is known, else one that lists the commands."""
    parser = _Parser(prog="maapf", description=DESCRIPTION, epilog=EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"maapf_mj {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                       metavar="COMMAND", title="commands")
    if command in COMMANDS:
        importlib.import_module(f"maapf_mj.commands.{COMMANDS[command]}").register(subparsers)
    else:  # `maapf --help`, a typo, no command: the table of commands is enough
        for name in COMMANDS:
            subparsers.add_parser(name, help=SUMMARIES[name])
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    interrupted = []
    main_thread = threading.current_thread() is threading.main_thread()
    if main_thread:
        # SIGTERM (`kill PID`) stops a command as Ctrl-C does, from the first moment: what is
        # written so far is kept. Ctrl-C while the libraries load makes `import mujoco` raise
        # ImportError ("initialization failed"), so remember that it came.
        def on_interrupt(signum: int, frame: object) -> None:
            interrupted.append(signum)
            raise KeyboardInterrupt(signal.Signals(signum).name)

        previous = {s: signal.signal(s, on_interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        try:
            args = build_parser(argv[0] if argv else None).parse_args(argv)
        except SystemExit as exc:  # a usage error (2, its line already printed) or --help (0)
            return exc.code if isinstance(exc.code, int) else 2
        return int(args.func(args) or 0)
    except MaapfError as exc:  # one line, also when a library's message (MuJoCo's) has several
        lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
        print(f"maapf: error: {' '.join(lines)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("maapf: interrupted", file=sys.stderr)
        return 130
    except ImportError:
        if not interrupted:
            raise
        print("maapf: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # stdout closed early (`maapf … | head`): stop quietly, as Unix tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    finally:
        if main_thread:
            for signum, handler in previous.items():
                signal.signal(signum, handler)


if __name__ == "__main__":
    sys.exit(main())
