"""The ``gaitlab`` command line: ``run`` (the app), ``openapi`` (export the schema)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path


def _cmd_run(_: argparse.Namespace) -> int:
    from gaitlab.config import get_settings
    from gaitlab.platform.runner import run

    return run(get_settings())


def _cmd_openapi(args: argparse.Namespace) -> int:
    from gaitlab.app import create_app

    schema = create_app().openapi()
    text = json.dumps(schema, indent=2, sort_keys=True) + "\n"
    if args.out == "-":
        sys.stdout.write(text)
    else:
        Path(args.out).write_text(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gaitlab", description="GaitLab: IMU gait analysis for clinics")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the app (embedded PostgreSQL unless DATABASE_URL is set)")
    run.set_defaults(func=_cmd_run)
    openapi = sub.add_parser("openapi", help="write the OpenAPI schema as JSON")
    openapi.add_argument("--out", default="-", help="output file (default: standard output)")
    openapi.set_defaults(func=_cmd_openapi)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
