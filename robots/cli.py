"""The ``stancelab`` command: ``stancelab analyse ROBOT ...``, ``stancelab robots`` and
``stancelab study run|report`` (:mod:`robots.study.cli`).

Bad input (an unknown robot, a terrain string or configuration file that cannot be used) ends
with a one-line error on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

import numpy as np

from stance2d.errors import StanceError

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, not usage + message
        cmd = self.prog.split()[-1]
        self.exit(EXIT_BAD_INPUT, f"stancelab: error: {message} (see stancelab {cmd} --help)\n")


class InputError(StanceError):
    """A command-line argument that cannot be used."""


def read_configuration(path: str) -> np.ndarray:
    """A configuration vector from ``.npy``, ``.json`` (a list, or an object with ``"q"``) or
    text (numbers separated by spaces, commas or newlines)."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"--q {path}: no such file")
    try:
        if p.suffix == ".npy":
            q = np.load(p, allow_pickle=False)
        elif p.suffix == ".json":
            obj = json.loads(p.read_text())
            q = obj["q"] if isinstance(obj, dict) and "q" in obj else obj
        else:
            text = p.read_text().strip()
            q = [float(t) for t in re.split(r"[\s,;]+", text) if t]
        q = np.asarray(q, dtype=float).ravel()
    except (ValueError, TypeError, KeyError, OSError, json.JSONDecodeError) as exc:
        raise InputError(f"--q {path}: not a list of numbers ({exc.__class__.__name__}: {exc})") from None
    return q


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "terrain"


def cmd_robots(args) -> int:
    from .catalog import CATALOG

    rows = [(e.name, e.kind, " ".join(e.feet), e.reference or "neutral (placed)", e.note) for e in CATALOG]
    if args.json:
        print(json.dumps([dict(zip(("name", "kind", "feet", "configuration", "note"), r, strict=True))
                          for r in rows], indent=2))
        return 0
    head = ("robot", "kind", "contact frames", "configuration", "note")
    w = [max(len(r[i]) for r in [*rows, head]) for i in range(4)]
    for r in [head, *rows]:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r[:4])) + "  " + r[4])
    return 0


def html_folder(path: str) -> Path:
    """The folder of ``--html PATH``, created if needed and checked writable."""
    folder = Path(path).parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--html {path}: cannot write it ({exc.strerror or exc})") from None
    if Path(path).is_dir() or not os.access(folder, os.W_OK):
        raise InputError(f"--html {path}: cannot write it (not a writable file path)")
    return folder


def cmd_analyse(args) -> int:
    from . import analyse, lump
    from .analyse import parse_friction

    friction, edges = parse_friction(args.friction)
    if args.html:  # before the analysis: a page that cannot be written fails at once
        html_folder(args.html)
    q = read_configuration(args.q) if args.q else None
    body = lump(args.robot, q=q, terrain=args.terrain, mu=args.mu, place=True if args.place else None)
    report = analyse(body, friction=args.friction, tol=args.tol)
    written = []
    robot = True  # the .glb's robot: loaded by save_pictures, or the HTML view's, loaded once
    if args.html:
        view = report.view()
        try:
            written.append(view.save(args.html))
        except OSError as exc:
            raise InputError(f"--html {args.html}: cannot write it ({exc.strerror or exc})") from None
        robot = view.robot
    if not args.no_pictures or args.out:
        out = Path(args.out or "stancelab-out")
        out.mkdir(parents=True, exist_ok=True)
        stem = out / f"{body.name}-{_slug(body.terrain.spec)}-{friction}{edges or ''}"
        written.append(stem.with_suffix(".json"))
        written[-1].write_text(report.to_json())
        if not args.no_pictures:
            written += report.save_pictures(stem, robot=robot)
    if args.json:
        print(report.to_json())
    else:
        print(report.table())
        for path in written:
            print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="stancelab", description="Where may a robot's centre of mass be, so that its "
                     "frictional contacts hold it against gravity? (Or & Rimon)")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True)
    a = sub.add_parser("analyse", help="a catalog robot standing on a terrain: region, support polygon, "
                       "margin")
    a.add_argument("robot", help="a catalog robot (see `stancelab robots`)")
    a.add_argument("--terrain", default=None, help="flat[:H] | slope:ANGLE[:AZIMUTH] | "
                   "stairs[:RISE:RUN[:AZ]] | trough[:ANGLE[:AZ]] | random[:SEED[:AMPLITUDE]] | mesh:PATH "
                   "(degrees, metres; default flat)")
    a.add_argument("--mu", type=float, default=0.6, help="friction coefficient (default 0.6)")
    a.add_argument("--friction", default="exact", help="exact | polyhedral[:EDGES] (default exact)")
    a.add_argument("--tol", type=float, default=1e-6, help="exact cones: certified tolerance in m (1e-6)")
    a.add_argument("--q", default=None, metavar="FILE", help="configuration (.npy, .json or text), "
                   "nq numbers; used as given unless --place")
    a.add_argument("--place", action="store_true", help="move the base so that the feet rest on the terrain")
    a.add_argument("--out", default=None, metavar="DIR", help="where to write the pictures and the JSON "
                   "(default ./stancelab-out)")
    a.add_argument("--no-pictures", action="store_true", help="do not draw the top view and 3D scene")
    a.add_argument("--json", action="store_true", help="print the analysis as JSON")
    a.add_argument("--html", default=None, metavar="FILE", help="write the 3D view (robot, terrain, "
                   "contacts, cones, CoM, region; layers switchable) as one self-contained HTML page")
    a.set_defaults(run=cmd_analyse)
    r = sub.add_parser("robots", help="list the catalog")
    r.add_argument("--json", action="store_true")
    r.set_defaults(run=cmd_robots)
    from .study.cli import add_commands as add_study

    add_study(sub, _Parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except StanceError as exc:
        print(f"stancelab: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
