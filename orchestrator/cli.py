"""The ``cranewear`` command: build and validate the FMUs, run studies and sweeps."""

from __future__ import annotations

import argparse
import sys
import traceback

from .errors import ConfigError, SimulationError


def _build(args) -> int:
    from fmus.build import build_all
    from . import native

    for path in build_all(args.out, args.names or None, args.force):
        print(f"built {path}")
    print(f"built {native.build()}")
    return 0


def _validate(args) -> int:
    from fmpy.validation import validate_fmu

    from fmus.build import build_all

    bad = 0
    for path in build_all(args.out, args.names or None):
        problems = validate_fmu(str(path))
        print(f"{path.name}: {'ok' if not problems else f'{len(problems)} problem(s)'}")
        for p in problems:
            print(f"  - {p}")
        bad += bool(problems)
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="cranewear", description="Wheel tread wear of stacker cranes by FMI co-simulation")
    ap.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = ap.add_subparsers(dest="command", required=True)

    b = sub.add_parser("build", help="build every FMU into fmus/build (and the master's native loop)")
    b.add_argument("names", nargs="*", help="only these FMUs")
    b.add_argument("--out", default=None, help="output folder (default fmus/build)")
    b.add_argument("--force", action="store_true", help="rebuild even when up to date")
    b.set_defaults(func=_build)

    v = sub.add_parser("validate", help="build if needed, then check every FMU with fmpy's validator")
    v.add_argument("names", nargs="*")
    v.add_argument("--out", default=None)
    v.set_defaults(func=_validate)

    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, SimulationError) as e:
        if args.debug:
            traceback.print_exc()
        print(f"error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # one readable message; the traceback on request
        if args.debug:
            raise
        print(f"error: {type(e).__name__}: {e} (run with --debug for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
