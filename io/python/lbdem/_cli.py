"""What the command-line entry points share: one way to report a bad input and exit."""
from __future__ import annotations

import argparse
import sys
from typing import Callable, List, Optional

from .errors import ReadError

BAD_INPUT = 2  # as lbdem's own exit code for bad input, and argparse's for a bad command line


def run(parser: argparse.ArgumentParser, body: Callable[[argparse.Namespace], int],
        argv: Optional[List[str]], intermixed: bool = False) -> int:
    """Parses argv with parser and runs body; a ReadError (or ValueError from a bad value) ends
    with "<prog>: error: <file>: <what is wrong>" on stderr and exit code 2."""
    args = parser.parse_intermixed_args(argv) if intermixed else parser.parse_args(argv)
    try:
        return body(args)
    except ReadError as e:
        print(f"{parser.prog}: error: {e}", file=sys.stderr)
        return BAD_INPUT


def comma_floats(text: str) -> List[float]:
    """argparse type: "0.5,1.6,3" -> [0.5, 1.6, 3.0], with an error naming the bad value."""
    out = []
    for part in text.split(","):
        try:
            out.append(float(part))
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{part}' in '{text}' is not a number "
                                             "(times are seconds separated by commas, e.g. 0.5,1.6,3)") from None
    return out
