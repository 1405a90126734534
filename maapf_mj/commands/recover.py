"""``maapf recover FILE.rrd.partial``: turn the recording of a run that was killed outright
(SIGKILL, a crash) into one that ``rerun rrd verify`` accepts (``docs/inspecting.md``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from maapf_mj.commands import SUMMARIES


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "recover", help=SUMMARIES["recover"],
        description="Rewrite FILE.rrd.partial (the recording of a run killed before it could "
                    "finish the file) with `rerun rrd merge` into FILE.rrd, check that with "
                    "`rerun rrd verify`, and remove the partial file. Nothing is removed if a "
                    "step fails.")
    p.add_argument("partial", type=Path, metavar="FILE.partial", help="the partial recording")
    p.add_argument("-o", "--out", type=Path, default=None,
                   help="where to write the recording (default: FILE without .partial; must "
                        "not exist)")
    p.set_defaults(func=_recover)


def _recover(args: argparse.Namespace) -> int:
    from maapf_mj.viz.rrdfile import recover

    out = recover(args.partial, args.out)
    print(f"recovered {args.partial} into {out} (verified; open with: rerun {out})")
    return 0
