"""The ``pipsym`` command line: ``pipsym derive | simulate | sweep | figure | reproduce``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

__all__ = ["main"]


def _cmd_derive(args: argparse.Namespace) -> int:
    from pipsym.derive.build import check_all, check_files, derive_all, derive_files  # SymPy

    if args.model and not args.check:
        try:
            derive_files(args.model, args.out or ".")
        except ValueError as err:  # ModelError: a bad model file, named in the message
            print(f"pipsym derive: error: {err}", file=sys.stderr)
            return 2
        return 0
    if args.check:
        stale = (check_files(args.model, args.out or ".", full=args.full) if args.model
                 else check_all(args.out, jobs=args.jobs, full=args.full))
        if stale:
            print("generated/ is stale: regenerate with `pipsym derive`", file=sys.stderr)
            for s in stale:
                print(f"  {s}", file=sys.stderr)
            return 1
        print("generated/ matches the model definitions")
        return 0
    derive_all(args.out, names=args.variant or None, jobs=args.jobs)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (subcommands register themselves here)."""
    parser = argparse.ArgumentParser(prog="pipsym", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("derive", help="regenerate generated/ from the model definitions")
    d.add_argument("--check", action="store_true",
                   help="exit non-zero, naming the stale files, if generated/ is out of date")
    d.add_argument("--full", action="store_true",
                   help="with --check: also regenerate everything and compare byte for byte")
    d.add_argument("--out", default=None, help="output folder (default: the package's generated/)")
    d.add_argument("--variant", action="append", help="only this variant (repeatable)")
    d.add_argument("--model", action="append",
                   help="derive this model file into --out (default: .) instead (repeatable)")
    d.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    d.set_defaults(func=_cmd_derive)
    try:
        from pipsym import commands  # runtime subcommands (simulate, sweep, figure, reproduce)
    except ImportError:
        commands = None
    if commands is not None:
        commands.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``pipsym`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError, RuntimeError) as err:  # clear message, no traceback
        # ValueError: pipsym's ParameterError, StoreError, KernelError; OSError: files;
        # RuntimeError: a lost Dask scheduler (SchedulerLostError), a failed paper case
        print(f"pipsym {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
