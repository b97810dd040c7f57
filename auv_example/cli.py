# cli.py - what the command lines share: the output directory, errors, exit codes
"""The pieces shared by ``python -m auv_example`` and ``python -m auv_example.campaign``."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ['EXIT_CODES', 'BAD_INPUT', 'output_dir', 'fail']

#: Exit code of the mission command by verdict.
EXIT_CODES = {'certified a priori': 0, 'certified a posteriori': 0, 'guarantee lost': 3}

#: Exit code of a bad input, or of a mission refused up front (the message says why).
BAD_INPUT = 2


def output_dir(path: str, create: bool = True) -> Path:
    """The ``--out`` directory, refused if it exists as something else (created if asked).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> output_dir(str(d / 'new')).is_dir()
    True
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {path}: exists and is not a directory")
    if create:
        out.mkdir(parents=True, exist_ok=True)
    return out


def fail(err: BaseException) -> int:
    """Print ``error: <message on one line>`` to stderr; the exit code of a bad input.

    Examples
    --------
    >>> fail(ValueError("no\\nway")) == BAD_INPUT
    True
    """
    print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
    return BAD_INPUT
