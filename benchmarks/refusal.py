"""Speed of the numpy re-check of infeasibility proofs, against the per-block check.

Every refusal of ``tsfuzzy.pdc`` and ``tsfuzzy.is_feasible`` rests on
``tsfuzzy.verify_infeasibility``: the solver's dual point is projected twenty times
onto ``A'z = 0`` and onto the cone of positive semidefinite blocks, and the result is
checked.  The cases are the refusals the AUV mission meets (its error model over the
mission's box and over the paper's, decay rates the LMIs cannot reach, with and without
an input bound from e0): the dual points are captured from ``tsfuzzy.pdc`` and the
check is timed on them, against the baseline in the same run, the same projection one
block at a time (one eigendecomposition per block, as the check did before it grouped
the blocks by size).  Both must give the same certificate (gap, residual, smallest
eigenvalue, validity).  Medians over ``--repeat`` runs, idle and with one other busy
process on the machine (a numpy matrix-product loop).

Usage: ``python benchmarks/refusal.py [--repeat N]``
"""

import argparse
import json
import multiprocessing
import os
import statistics
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
import tsfuzzy.infeasibility as infeasibility  # noqa: E402
import tsfuzzy.pipeline as pipeline  # noqa: E402
from auv_example.tracking import PAPER_ENVELOPE, PAPER_ERROR_BOX, error_tssystem  # noqa: E402
from tsfuzzy.conic import smat, svec  # noqa: E402

MISSION_BOX = {'re': (-0.5, 0.5), 'ue': (-1.5, 1.5), 'psie': (-np.pi / 4, np.pi / 4)}
MISSION_ENVELOPE = {'u_d': (4.888, 5.0), 'v_d': (-0.882, 1.051), 'r_d': (-0.1, 0.0833)}
E0 = [-3.0, 3.0, np.deg2rad(5.0), -0.5, 0.0, 0.0]


def busy_loop(stop):
    """One other busy process: BLAS products until told to stop."""
    a = np.random.default_rng(0).normal(size=(400, 400))
    while not stop.is_set():
        a = np.tanh(a @ a.T / 400.0)


def per_block(prob, z):
    """The baseline: the same check with one eigendecomposition per block."""
    z = np.asarray(z, dtype=float) / np.linalg.norm(z)
    project = infeasibility._nullspace_projector(prob.A)

    def cone(z):
        z = z.copy()
        for i, p in enumerate(prob.sizes):
            rows = prob.block_rows(i)
            if p == 1:
                z[rows] = np.maximum(z[rows], 0.0)
                continue
            w, V = np.linalg.eigh(smat(z[rows], p))
            z[rows] = svec((V * np.maximum(w, 0.0)) @ V.T)
        return z
    for _ in range(infeasibility._ALTERNATIONS):
        z = cone(project(z))
    z = z / np.linalg.norm(z)
    low = min(float(z[prob.block_rows(i)][0]) if p == 1 else
              float(np.linalg.eigvalsh(smat(z[prob.block_rows(i)], p))[0])
              for i, p in enumerate(prob.sizes))
    return float(prob.b @ z), float(np.linalg.norm(prob.A.T @ z)), low


def captured_refusals() -> list:
    """``(name, problem, dual point)`` of every refusal the cases end in."""
    cases = []
    for label, box, env in (('mission box', MISSION_BOX, MISSION_ENVELOPE),
                            ("paper's box", PAPER_ERROR_BOX, PAPER_ENVELOPE)):
        ts = error_tssystem(error_box=box, envelope=env)
        for alpha in (0.5, 2.0):
            for extra in ((), (tsfuzzy.InputBound([0.5, 0.3], E0, 1.0),)):
                name = f"{label}, DecayRate({alpha:g})" + (" + InputBound" if extra else "")
                cases.append((name, ts, (tsfuzzy.DecayRate(alpha), *extra)))
    out, current = [], []
    original = pipeline.verify_infeasibility

    def capture(prob, z, b=None):
        if b is None or b is prob.b:
            out.append((current[-1], prob, z))
        return original(prob, z, b)
    pipeline.verify_infeasibility = capture
    try:
        for name, ts, crit in cases:
            current.append(name)
            try:
                tsfuzzy.pdc(ts, *crit, hints=False)
            except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
                pass
    finally:
        pipeline.verify_infeasibility = original
    return [(name, prob, z) for name, prob, z in out if z is not None and np.any(z)]


def timed(f, repeat: int) -> tuple:
    times, value = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), value


def run(refusals, repeat: int) -> dict:
    rows = {}
    for k, (name, prob, z) in enumerate(refusals):
        t_new, cert = timed(lambda p=prob, z=z: tsfuzzy.verify_infeasibility(p, z), repeat)
        t_old, (gap, residual, low) = timed(lambda p=prob, z=z: per_block(p, z), repeat)
        same = bool(np.isclose(cert.gap, gap, rtol=1e-9, atol=1e-15)
                    and np.isclose(cert.residual, residual, rtol=1e-6, atol=1e-15)
                    and np.isclose(cert.min_eig, low, rtol=1e-6, atol=1e-15))
        rows[f"{k}: {name}"] = dict(blocks=len(prob.sizes), grouped_ms=1e3 * t_new,
                                    per_block_ms=1e3 * t_old, ratio=t_new / t_old,
                                    valid=cert.valid, same_certificate=same)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=5)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    refusals = captured_refusals()
    report = {'machine': {'cpus': os.cpu_count(), 'numpy': np.__version__},
              'repeat': args.repeat, 'refusals': len(refusals)}
    for mode in ('idle', 'busy'):
        stop = multiprocessing.Event()
        other = multiprocessing.Process(target=busy_loop, args=(stop,)) if mode == 'busy' \
            else None
        if other is not None:
            other.start()
        try:
            table = run(refusals, args.repeat)
        finally:
            if other is not None:
                stop.set()
                other.join()
        report[mode] = table
        report[f'{mode}_median_ratio'] = statistics.median(r['ratio'] for r in table.values())
        report[f'{mode}_all_same_certificate'] = all(r['same_certificate']
                                                     for r in table.values())
    print(json.dumps(report, indent=1, default=float))


if __name__ == '__main__':
    main()
