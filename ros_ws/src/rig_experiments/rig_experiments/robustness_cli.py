"""The options the robustness study scripts share (scripts/*_robustness.py of Tran, Ali and Liu 2021).

``--out``, ``--seeds``, ``--processes``, ``--config`` and the option types; a bad value is a usage
error (exit 2) before any run, and ``--out`` is only created once the study has run.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

from controller_nodes.errors import ParameterError

T = TypeVar("T")


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def scales(text: str) -> list[float]:
    """Comma-separated mismatch scales, each finite and >= 0 (0: the nominal plant; a study's parameters
    may ask more, e.g. > 0)."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of numbers") from None
    if not values:
        raise argparse.ArgumentTypeError("no scale given")
    if any(not math.isfinite(v) or v < 0.0 for v in values):
        raise argparse.ArgumentTypeError(f"--scales expects finite numbers >= 0, got {text!r}")
    return values


def add_common_arguments(parser: argparse.ArgumentParser, seeds_help: str) -> None:
    """``--out``, ``--seeds``, ``--processes`` and ``--config``."""
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--seeds", type=positive_int, help=seeds_help)
    parser.add_argument("--processes", type=positive_int, default=2, help="worker processes (1: in this one)")
    parser.add_argument("--config", type=Path, help="a robustness YAML instead of the package's")


def checked_params(parser: argparse.ArgumentParser, args: argparse.Namespace,
                   load: Callable[[Path | None, Mapping[str, Any] | None], T], overrides: Mapping[str, Any]) -> T:
    """The study's parameters from ``--config`` with ``overrides``; a usage error names what is wrong."""
    if args.config is not None and not args.config.is_file():
        parser.error(f"--config {args.config}: no such file")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out} is a file, expected a directory")
    try:
        return load(args.config, dict(overrides) or None)
    except ParameterError as exc:
        parser.error(str(exc))
        raise  # parser.error exits
