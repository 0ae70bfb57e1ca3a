"""``stancelab study run SPEC.toml --out DIR [--n-jobs N] [--scheduler ADDRESS]`` and
``stancelab study report DIR``: registered on the ``stancelab`` parser by :func:`add_commands`.

Bad input (a spec that does not check, a folder of another study) is a
:class:`stance2d.StanceError`, which the ``stancelab`` command prints on one line with exit
status 2. Ctrl-C keeps the finished chunks and exits with status 130.
"""

from __future__ import annotations

import sys

EXIT_INTERRUPTED = 130


def cmd_run(args) -> int:
    from .engine import missing, run
    from .spec import load

    spec = load(args.spec)
    scheduler = args.scheduler
    cluster = None
    if scheduler is not None and scheduler.startswith("local"):
        from .engine import local_cluster

        n = scheduler.partition(":")[2]
        cluster = local_cluster(int(n) if n.isdigit() else 2)
        scheduler = cluster.scheduler_address
    try:
        res = run(args.spec, args.out, n_jobs=args.n_jobs, scheduler=scheduler)
    except KeyboardInterrupt:
        left = len(missing(spec, args.out))
        print(f"stancelab: interrupted; {spec.chunks - left} of {spec.chunks} chunks are in {args.out} "
              "(rerun the same command to finish)", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        if cluster is not None:
            cluster.close()
    print(f"{spec.name}: {res.cases} cases in {res.chunks} chunks ({res.computed} computed, {res.skipped} "
          f"already done) in {res.seconds:.1f} s on {res.backend}; results in {res.out}")
    return 0


def cmd_report(args) -> int:
    from .report import report

    rep = report(args.dir, draw=not args.no_figures)
    print(rep.text)
    for p in rep.figures:
        print(f"wrote {p}")
    return 0


def add_commands(sub, parser_class=None) -> None:
    """Add the ``study`` command (with ``run`` and ``report``) to an argparse subparsers object;
    each leaf sets ``run`` to the function that executes it."""
    kw = {"parser_class": parser_class} if parser_class is not None else {}
    study = sub.add_parser("study", help="studies at scale: run a spec on processes or a Dask cluster, "
                           "report")
    ss = study.add_subparsers(dest="study_command", required=True, **kw)
    r = ss.add_parser("run", help="run (or resume) a study spec")
    r.add_argument("spec", help="the study spec (TOML)")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder (rerun into it to resume)")
    r.add_argument("--n-jobs", type=int, default=None, metavar="N",
                   help="worker processes (joblib loky; default all cores, 1: this process)")
    r.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler tcp://HOST:PORT (or local[:N] for a LocalCluster of N workers)")
    r.set_defaults(run=cmd_run)
    p = ss.add_parser("report", help="summary table and standard figures of a finished study")
    p.add_argument("dir", metavar="DIR", help="the study's output folder")
    p.add_argument("--no-figures", action="store_true", help="print the summary only")
    p.set_defaults(run=cmd_report)
