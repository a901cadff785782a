"""The one error the readers raise: a file that is missing or not what lbdem writes."""
from __future__ import annotations

import os
from typing import Union

PathLike = Union[str, "os.PathLike[str]"]


class ReadError(Exception):
    """An output file that is missing, truncated, corrupt or not an lbdem file.

    The message is ``"<path>: <what is wrong>"``; ``path`` and ``problem`` hold the two parts.
    """

    def __init__(self, path: PathLike, problem: str) -> None:
        super().__init__(f"{os.fspath(path)}: {problem}")
        self.path = os.fspath(path)
        self.problem = problem
