# mission.py - the AUV pipeline as one command
"""Command-line entry point of the AUV application (work in progress).

For now it builds the TS model of the tracking-error dynamics over the
paper's error box and reference envelope and reports its exactness.

"""

from __future__ import annotations

import argparse
import time

from .tracking import error_tssystem

__all__ = ['main']


def main(argv: list[str] | None = None) -> int:
    """Run the AUV example; returns the process exit code."""
    parser = argparse.ArgumentParser(prog="python -m auv_example", description=__doc__)
    parser.parse_args(argv)
    t0 = time.perf_counter()
    ts = error_tssystem()
    print(ts)
    chk = ts.check_exact(samples=2000)
    print(f"built in {time.perf_counter() - t0:.2f} s; max |sum w_k A_k - F| = {chk.A:.2e} "
          f"over {chk.samples} random points of the domain")
    return 0
