"""``backhand sweep SPEC.toml --out RESULTS.nc``: a declarative sweep (docs/sweeps.md)."""

from __future__ import annotations

import sys

from backhand.cli import checks


def register(subparsers) -> None:
    cmd = subparsers.add_parser("sweep", help="many runs from a TOML spec: a grid and/or seeded samples over "
                                              "parameter paths, racket, impact place and arm -> one NetCDF")
    cmd.add_argument("spec", metavar="SPEC.toml", help="the sweep (docs/sweeps.md)")
    cmd.add_argument("--out", required=True, metavar="RESULTS.nc", help="the results as one xarray Dataset (NetCDF)")
    _where_arguments(cmd, "sweep")
    cmd.set_defaults(handler=_sweep)
    register_session(subparsers)


def _where_arguments(cmd, what: str) -> None:
    """Resuming, and where the runs go: the local cores, a local Dask cluster or an existing one."""
    cmd.add_argument("--resume", action="store_true",
                     help=f"finish an interrupted {what} into the same --out, recomputing nothing finished")
    cmd.add_argument("--workers", type=int, help="processes (or Dask workers) to use (default: every core)")
    where = cmd.add_mutually_exclusive_group()
    where.add_argument("--dask", action="store_true", help="run on a local Dask distributed cluster")
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://host:8786)")
    cmd.add_argument("--json", action="store_true", help="print one JSON object on standard output")


def _sweep(args) -> int:
    from backhand.cli.destinations import check_file
    from backhand.cli.output import emit
    from backhand.studies.sweep import load_spec, run_sweep

    out = check_file("--out", args.out, ("nc",))
    checks.bounded("--workers", args.workers, 1, 4096, "a number of workers")
    _need_xarray()
    spec = load_spec(args.spec)
    backend = "dask" if args.dask or args.scheduler else "local"
    result = _with_bar(spec.run_count, "sweep", lambda progress: run_sweep(
        spec, out, resume=args.resume, backend=backend, workers=args.workers, scheduler=args.scheduler,
        progress=progress))
    facts = {"out": str(out), "runs": result.runs, "failed": result.failed, "resumed": result.resumed,
             "wall_s": result.wall_s, "backend": backend, "dimensions": dict(zip(spec.dimensions, spec.shape,
                                                                                   strict=True))}
    emit(facts, args.json, f"{result.runs} runs ({result.failed} failed, {result.resumed} from before) -> {out} "
                           f"in {result.wall_s:.1f} s")
    return 0


def _need_xarray() -> None:
    from backhand.errors import InputError

    try:
        import netCDF4  # noqa: F401
        import xarray  # noqa: F401
    except ImportError:
        raise InputError("--out", "writing NetCDF needs xarray and netCDF4", "pip install 'backhand[netcdf]'") from None


def _with_bar(total: int, label: str, work):
    from tqdm import tqdm

    bar = tqdm(total=total, desc=label, unit="run", file=sys.stderr, disable=None, smoothing=0.1)
    try:
        return work(bar.update)
    finally:
        bar.close()


def register_session(subparsers) -> None:
    cmd = subparsers.add_parser("session", help="a session of strokes struck where players of each level hit the "
                                                "face: per-stroke and accumulated elbow load")
    cmd.add_argument("--players", default="recreational,elite",
                     help="comma list of player levels (skilled, intermediate, novice; elite, recreational) "
                          "or CSV files of impact places "
                          "(columns along_mm,across_mm); default recreational,elite")
    cmd.add_argument("--strokes", type=int, default=200, help="strokes per player (default 200)")
    checks.trial_arguments(cmd, default="36", what=": the swing every stroke repeats")
    cmd.add_argument("--racket", help="racket preset or .toml file (default: the trial's)")
    cmd.add_argument("--arm", help=checks.ARM_HELP)
    cmd.add_argument("--seed", type=int, default=0, help="random seed of the impact places (default 0)")
    cmd.add_argument("--hold", metavar="LEVEL",
                     help="how every stroke is held: a player level (skilled, intermediate, novice) whose "
                          "preparation and swing the strokes use, as options.player_level; default the trial's own")
    cmd.add_argument("--out", metavar="DIR", help="write strokes.nc, strokes.csv, session.json and two figures here")
    _where_arguments(cmd, "session")
    cmd.set_defaults(handler=_session)


def _session(args) -> int:
    from backhand.cli.destinations import Staged, check_folder
    from backhand.cli.output import emit
    from backhand.studies import session

    checks.seed(args.seed)
    checks.bounded("--workers", args.workers, 1, 4096, "a number of workers")
    checks.bounded("--strokes", args.strokes, 1, session.MAX_STROKES, "a number of strokes")
    players = session.resolve_players([p.strip() for p in args.players.split(",") if p.strip()])
    if not players:
        from backhand.errors import InputError

        raise InputError("--players", "no player given", "give e.g. recreational,elite")
    if args.hold:
        from backhand.presets.players import canonical

        canonical(args.hold, "--hold")  # refused before any work
    arm = checks.arm(args.arm).get("options.arm", "angle-driven")
    out = check_folder("--out", args.out)
    _need_xarray()
    trial = checks.load_trial_arg(args)
    subject = checks.subject_arg(args, trial)  # checked here; the workers read it again
    backend = "dask" if args.dask or args.scheduler else "local"
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    report, dataset, strokes = _with_bar(1 + args.strokes * len(players), "session", lambda progress: (
        session.run_session(players, args.strokes, trial, trial_file=args.trial_file,
                            subject_file=subject.origin if subject is not None else None, racket=args.racket, arm=arm,
                            seed=args.seed, out=out / "strokes.nc" if out else None, hold=args.hold,
                            resume=args.resume,
                            backend=backend, workers=args.workers, progress=progress)))
    if out is not None:
        import json

        import pandas as pd

        from backhand.report.session import distributions_figure, face_figure

        measures = session.session_measures(arm, next(iter(strokes.values())))
        with Staged() as staged:
            rows = pd.concat([pd.DataFrame({"player": name, **{k: v for k, v in s.items()}})
                              for name, s in strokes.items()])
            rows.to_csv(staged.path(out / "strokes.csv"), index=False)
            face_figure(report, strokes, staged.path(out / "face.png"))
            distributions_figure(report, strokes, measures, staged.path(out / "distributions.png"))
            staged.path(out / "session.json").write_text(json.dumps(report, indent=1, allow_nan=False))
        report["outputs"] = {name: str(out / name) for name in
                             ("strokes.nc", "strokes.csv", "face.png", "distributions.png", "session.json")}
    emit(report, args.json, _session_text(report))
    return 0


def _session_text(report: dict) -> str:
    lines = [f"trial {report['trial']}, {report['racket']}, {report['arm']} arm, held as {report['hold']}; "
             "centre impact: "
             + ", ".join(f"{k} {v:.4g}" for k, v in report["centre_impact"].items())]
    for name, p in report["players"].items():
        lines.append(f"{name} ({p['strokes']} strokes, {p['failed']} failed):")
        for key, acc in p["accumulated"].items():
            spread = p[key]
            where = ", ".join(f"{v:.4g}" for v in spread) if spread else "undefined"
            above = f"; {acc['count_above']} above {acc['threshold']:.4g}" if "threshold" in acc else ""
            lines.append(f"  {key} 5/50/95 %: {where}; sum of |peaks| {acc['sum']:.4g}{above}")
    return "\n".join(lines)
