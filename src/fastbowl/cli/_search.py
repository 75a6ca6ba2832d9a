"""The search options shared by ``determine``, ``match``, ``optimise`` and ``study``: one
definition of --method, --evaluations, --seed, --workers, --scheduler, --checkpoint, --resume and
--plot, and their translation into ``fastbowl.optimise.minimize`` arguments."""

from __future__ import annotations

import argparse


def add_search_arguments(p: argparse.ArgumentParser, *, default_method: str,
                         default_evaluations, methods=("sa", "ga", "cmaes"),
                         scheduler: bool = True, evaluations_type=int,
                         evaluations_help: str | None = None) -> None:
    p.add_argument("--method", choices=methods, default=default_method,
                   help=f"optimiser (default {default_method})")
    p.add_argument("--evaluations", type=evaluations_type, default=default_evaluations, metavar="N",
                   help=evaluations_help or f"simulation budget (default {default_evaluations})")
    p.add_argument("--seed", type=int, default=1, metavar="S", help="random seed (default 1)")
    p.add_argument("--workers", type=int, default=None, metavar="W",
                   help="local worker processes (default: all cores)")
    if scheduler:
        p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="Dask scheduler address (tcp://host:port); overrides --workers")
    p.add_argument("--checkpoint", default=None, metavar="FILE",
                   help="SQLite run file: every evaluation and the optimiser state")
    p.add_argument("--resume", action="store_true", help="continue the run in --checkpoint")
    p.add_argument("--plot", action="store_true", help="write the figures as PNG")


def search_kwargs(args) -> dict:
    """``minimize`` keyword arguments from the parsed search options."""
    return dict(method=args.method, seed=args.seed, max_evaluations=args.evaluations,
                workers=args.workers, scheduler=getattr(args, "scheduler", None),
                checkpoint=args.checkpoint, resume=args.resume)
