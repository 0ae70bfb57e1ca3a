"""The ``stancelab`` command: ``stancelab analyse ROBOT ...``, ``stancelab robots`` and
``stancelab study run|report`` (:mod:`robots.study.cli`).

One function builds each subcommand's arguments (``add_analyse``, ``add_robots``) and one runs it
(``cmd_analyse``, ``cmd_robots``); output files go through :func:`output_folder` (checked before
any work) and :func:`claim_outputs` (never overwrites without ``--force``), so a new subcommand or
flag reuses them.

Exit status: 0 done; 1 ``--check`` failed (the CoM is not certainly balanced, or the region is
empty); 2 bad input (an unknown robot, a terrain string, configuration file or output folder that
cannot be used, an output file that exists), with a one-line error on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import sys
from pathlib import Path

import numpy as np

from stance2d.errors import StanceError

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_CODES = ("exit status: 0 done; 1 --check failed (the CoM is not certainly balanced, or the region "
              "is empty); 2 bad input (one line on stderr)")

JSON_SUFFIX = ".json"
PICTURE_SUFFIXES = ("-top.png", "-scene.glb")  # Analysis.save_pictures' names


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, not usage + message
        self.exit(EXIT_BAD_INPUT, f"stancelab: error: {message} (see {self.prog} --help)\n")


class InputError(StanceError):
    """A command-line argument that cannot be used."""


# ---------------------------------------------------------------------------------- inputs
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


# ---------------------------------------------------------------------------------- outputs
def slug(text: str) -> str:
    """``text`` as a file-name piece: runs of characters other than letters, digits, ``.``, ``_``
    and ``-`` become ``_`` (so ``random:0:0.07`` is ``random_0_0.07``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(text)).strip("_") or "x"


def output_folder(out: str | None) -> Path | None:
    """The folder ``--out`` names, created if missing and checked writable before any work is
    done (a one-line :class:`InputError` otherwise); ``None`` without ``--out``: no files."""
    if out is None:
        return None
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise InputError(f"--out {out}: the folder is not writable")
    return p


def claim_outputs(folder: Path, stem: str, suffixes: tuple[str, ...], force: bool) -> list[Path]:
    """The paths ``folder/(stem + suffix)``; an :class:`InputError` if one exists and not ``force``
    (a result is never silently overwritten). ``stem`` may hold dots: suffixes are appended."""
    paths = [folder / (stem + s) for s in suffixes]
    taken = [p for p in paths if p.exists()]
    if taken and not force:
        more = f" (and {len(taken) - 1} more)" if len(taken) > 1 else ""
        raise InputError(f"{taken[0]} exists{more}; pass --force to overwrite it, or choose another --out")
    return paths


def run_stem(args, body, friction: str, edges: int | None) -> str:
    """One name for one run: robot, terrain spec with its parameters, mu, friction model (and the
    configuration file, placement and tolerance when given), e.g.
    ``hyq-random_0_0.07-mu0.6-polyhedral8``. The JSON, PNG and GLB of a run share it."""
    parts = [body.name, slug(body.terrain.spec), f"mu{args.mu:g}", friction + (str(edges) if edges else "")]
    if args.q:
        parts.append("q_" + slug(Path(args.q).stem) + ("_placed" if args.place else ""))
    if args.tol is not None:
        parts.append(f"tol{args.tol:g}")
    if getattr(args, "lift", None):
        parts.append("lift_" + slug("_".join(args.lift)))
    if getattr(args, "move", None) or getattr(args, "joints", None):
        moving = "_".join([*(args.move or []), *([args.joints] if args.joints else [])])
        parts.append("move_" + slug(moving) + f"_qdd{slug(args.qdd or '1')}"
                     + (f"_qd{slug(args.qd)}" if args.qd else ""))
    return "-".join(parts)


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


def _say_written(paths: list[Path], to_stderr: bool) -> None:
    for path in paths:
        print(f"wrote {path}", file=sys.stderr if to_stderr else sys.stdout)


# ---------------------------------------------------------------------------------- robots
def add_robots(sub) -> None:
    r = sub.add_parser("robots", help="list the catalog", description="The catalog's robots, their contact "
                       "frames and the configuration `stancelab analyse` stands them in.")
    r.add_argument("--json", action="store_true", help="print the catalog as JSON")
    r.set_defaults(run=cmd_robots)


def cmd_robots(args) -> int:
    from .catalog import CATALOG

    rows = [(e.name, e.kind, " ".join(e.feet), e.configuration, e.note) for e in CATALOG]
    if args.json:
        print(json.dumps([dict(zip(("name", "kind", "feet", "configuration", "note"), r, strict=True))
                          for r in rows], indent=2, ensure_ascii=False))
        return EXIT_OK
    head = ("robot", "kind", "contact frames", "configuration", "note")
    w = [max(len(r[i]) for r in [*rows, head]) for i in range(4)]
    for r in [head, *rows]:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r[:4])) + "  " + r[4])
    return EXIT_OK


# ---------------------------------------------------------------------------------- analyse
def add_analyse(sub) -> None:
    a = sub.add_parser("analyse", help="a catalog robot standing on a terrain: region, support polygon, "
                       "margin", description="A catalog robot standing on a terrain: its equilibrium region, "
                       "support polygon and the CoM's margin, as a table (or --json). Files are written "
                       "only with --out.", epilog=EXIT_CODES)
    a.add_argument("robot", help="a catalog robot (see `stancelab robots`)")
    a.add_argument("--terrain", default=None, help="flat[:H] | slope:ANGLE[:AZIMUTH] | "
                   "stairs[:RISE:RUN[:AZ]] | trough[:ANGLE[:AZ]] | random[:SEED[:AMPLITUDE]] | mesh:PATH "
                   "(degrees, metres; default flat)")
    a.add_argument("--mu", type=float, default=0.6, help="friction coefficient (default 0.6)")
    a.add_argument("--friction", default="exact", help="exact | polyhedral[:EDGES] (default exact; "
                   "polyhedral alone has 8 edges)")
    a.add_argument("--tol", type=float, default=None, help="exact cones: certified tolerance in m "
                   "(default 1e-6)")
    a.add_argument("--q", default=None, metavar="FILE", help="configuration (.npy, .json or text), "
                   "nq numbers; used as given unless --place")
    a.add_argument("--place", action="store_true", help="move the base so that the feet rest on the terrain")
    a.add_argument("--out", default=None, metavar="DIR", help="write the JSON, the top view (PNG) and the 3D "
                   "scene (GLB) of the run into DIR, named after the run (robot, terrain, mu, friction); "
                   "without --out nothing is written")
    a.add_argument("--force", action="store_true", help="overwrite files of the same run in --out")
    a.add_argument("--no-pictures", action="store_true", help="with --out: write only the JSON")
    a.add_argument("--json", action="store_true", help="print the analysis as JSON (the files written "
                   "are then listed on stderr)")
    a.add_argument("--check", action="store_true", help="exit with status 1 unless the CoM is certainly "
                   "balanced (inside a non-empty region)")
    a.add_argument("--html", default=None, metavar="FILE", help="write the 3D view (robot, terrain, "
                   "contacts, cones, CoM, region; layers switchable) as one self-contained HTML page "
                   "(refused if it exists, unless --force)")
    add_torque_arguments(a)
    add_limb_arguments(a)
    a.set_defaults(run=cmd_analyse)


def add_limb_arguments(a: argparse.ArgumentParser) -> None:
    """The moving-limb flags of ``stancelab analyse`` (the robust analysis, :mod:`robots.limbs`)."""
    a.add_argument("--move", action="append", default=None, metavar="LIMB", help="a limb that moves "
                   "(e.g. arm_left, LF; repeatable): the robust analysis against its inertial wrenches")
    a.add_argument("--joints", default=None, metavar="J1,J2", help="joints that move (instead of, or "
                   "besides, --move)")
    a.add_argument("--qdd", default=None, metavar="RAD_S2", help="joint acceleration bound (rad/s², "
                   "one number or one per joint; default 1)")
    a.add_argument("--qd", default=None, metavar="RAD_S", help="joint velocity bound (rad/s; default 0)")
    a.add_argument("--lift", action="append", default=None, metavar="FOOT", help="drop a foot from the "
                   "stance by limb or frame name (e.g. LF; repeatable)")


def _bound(text: str, flag: str):
    """``--qdd 5`` or ``--qdd 5,5,3``: a number or one per joint (checked by limb_disturbance)."""
    try:
        vals = [float(t) for t in re.split(r"[\s,;]+", text.strip()) if t]
    except ValueError:
        raise InputError(f"{flag} {text}: expected a number or comma-separated numbers") from None
    if not vals:
        raise InputError(f"{flag}: expected a number")
    return vals[0] if len(vals) == 1 else vals


def disturbance_of(args, body):
    """The limb disturbance ``--move`` / ``--joints`` with ``--qdd`` / ``--qd`` ask for, or ``None``."""
    from .limbs import limb_disturbance

    if not args.move and not args.joints:
        if args.qdd is not None or args.qd is not None:
            raise InputError("--qdd/--qd: name the moving limb with --move (or --joints)")
        return None
    joints = [j for j in re.split(r"[\s,]+", args.joints) if j] if args.joints else None
    qdd = 1.0 if args.qdd is None else _bound(args.qdd, "--qdd")
    qd = 0.0 if args.qd is None else _bound(args.qd, "--qd")
    try:
        return limb_disturbance(body, limb=args.move or None, joints=joints, qdd=qdd, qd=qd)
    except StanceError as exc:  # name the flag: qdd -> --qdd
        msg = str(exc)
        for field in ("qdd", "qd"):
            if msg.startswith(field + " "):
                msg = "--" + msg
                break
        raise InputError(msg) from None


def _torque_option(args) -> object:
    """``--torque-limits`` (the model's effortLimit) or ``--torque-limit N`` (N m, every joint)."""
    if getattr(args, "torque_limit", None) is not None:
        if args.torque_limits:
            raise InputError("--torque-limits and --torque-limit: give one of them")
        if not np.isfinite(args.torque_limit) or args.torque_limit < 0:
            raise InputError(f"--torque-limit must be a non-negative number of N m, got {args.torque_limit}")
        return float(args.torque_limit)
    return True if getattr(args, "torque_limits", False) else None


def add_torque_arguments(parser: argparse.ArgumentParser) -> None:
    """The actuation flags of ``stancelab analyse``."""
    parser.add_argument("--torque-limits", action="store_true", help="also bound every actuated joint's "
                        "static torque by the model's effortLimit (the region with actuation)")
    parser.add_argument("--torque-limit", type=float, default=None, metavar="NM",
                        help="as --torque-limits, with this bound (N m) on every joint")


def cmd_analyse(args) -> int:
    from . import analyse, lump
    from .analyse import parse_friction

    friction, edges = parse_friction(args.friction)
    if args.tol is not None and friction != "exact":
        raise InputError("--tol applies to exact cones only (--friction exact)")
    torque = _torque_option(args)
    folder = output_folder(args.out)  # before any work: a bad folder or page costs nothing
    if args.html:
        html_folder(args.html)
        claim_outputs(Path(args.html).parent, Path(args.html).name, ("",), args.force)
    q = read_configuration(args.q) if args.q else None
    body = lump(args.robot, q=q, terrain=args.terrain, mu=args.mu, place=True if args.place else None,
                lift=args.lift)
    disturbance = disturbance_of(args, body)
    paths = []
    if folder is not None:
        suffixes = (JSON_SUFFIX,) if args.no_pictures else (JSON_SUFFIX, *PICTURE_SUFFIXES)
        paths = claim_outputs(folder, run_stem(args, body, friction, edges), suffixes, args.force)
    options = {"edges": edges} if friction == "polyhedral" else {"tol": args.tol}
    # the first region in a process includes numba's compilation: a friction-only warm-up first,
    # so the table's time is a warm one and the first call's is shown beside it
    first = analyse(body, friction=friction, **options)
    report = analyse(body, friction=friction, torque_limits=torque, disturbance=disturbance, **options)
    report = dataclasses.replace(report, first_seconds=first.seconds)
    written = []
    robot = True  # the .glb's robot: loaded by save_pictures, or the HTML view's, loaded once
    if args.html:
        view = report.view()
        try:
            written.append(Path(view.save(args.html)))
        except OSError as exc:
            raise InputError(f"--html {args.html}: cannot write it ({exc.strerror or exc})") from None
        robot = view.robot
    if paths:
        paths[0].write_text(report.to_json(), encoding="utf-8")
        written.append(paths[0])
        if not args.no_pictures:
            written += report.save_pictures(str(paths[0])[: -len(JSON_SUFFIX)], robot=robot)
    if args.json:
        print(report.to_json())
        _say_written(written, to_stderr=True)
    else:
        print(report.table())
        _say_written(written, to_stderr=False)
    if args.check and not report.balanced:
        print(f"stancelab: check failed: {report.summary}", file=sys.stderr)
        return EXIT_CHECK_FAILED
    return EXIT_OK


# ---------------------------------------------------------------------------------- main
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="stancelab", description="Where may a robot's centre of mass be, so that its "
                     "frictional contacts hold it against gravity? (Or & Rimon)", epilog=EXIT_CODES)
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True, metavar="COMMAND")
    add_analyse(sub)
    add_robots(sub)
    from .study.cli import add_commands as add_study

    add_study(sub, _Parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    if not argv:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except StanceError as exc:
        print(f"stancelab: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a file that cannot be written after all (disk full, removed folder)
        print(f"stancelab: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
