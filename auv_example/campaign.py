# campaign.py - Monte Carlo robustness of one design, locally or on a Dask cluster
"""Monte Carlo campaign: how one certified design does off its nominal mission.

``python -m auv_example.campaign --runs N --seed S [--config FILE]
[--scheduler ADDRESS] [--workers K] [--out DIR]``

The mission of the configuration is designed and flown once, nominally
(:func:`auv_example.mission.run_mission`); the same controller then flies
``N`` missions under conditions drawn from the ``[campaign]`` table of the
mission file (uniformly, independently): the simulated vehicle's masses and
damping scaled per axis (parameter mismatch), an irrotational ocean current
of random speed and direction (:class:`~auv_example.vehicle.OceanCurrent`),
a random initial error, and optional measurement noise on the state the
controller sees.  Each run records its ``sample`` and, with the key names of
``summary.json``, its position errors, whether the error stayed in the
validity box, the verdict, thrust peaks and time in saturation, whether the
sampled vehicle can fly the mission at all within its thrust limits
(:func:`~auv_example.actuators.flyable`: no controller keeps such a vehicle unsaturated on the
path), and the ``worker`` that ran it.

Runs are independent tasks on a :class:`concurrent.futures.Executor`: a local
process pool by default, the executor of a ``distributed.Client(ADDRESS)``
with ``--scheduler``.  Per-run random streams come from
``numpy.random.SeedSequence(S).spawn(N)``, and every run is a deterministic
function of the design and its sample, so the same seed gives the same
samples and results on any executor.

"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from concurrent.futures import as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import tsfuzzy

from .actuators import flyable
from .cli import fail, output_dir
from .closed_loop import closed_loop, initial_state, saturate
from .config import load_config
from .evaluation import (
    commanded_thrust,
    converged,
    in_box,
    mission_verdict,
    saturated_seconds,
    weight_matrix,
)
from .executors import CONNECT_TIMEOUT, task_executor, worker_name
from .guarantee import MissionGuarantee
from .mission import run_mission
from .reference import Reference, segment_index
from .report import summary
from .tracking import tracking_error
from .vehicle import AUVParameters, OceanCurrent

__all__ = ['CampaignDesign', 'prepare', 'sample_conditions', 'run_one', 'run_campaign',
           'campaign_summary', 'write_campaign', 'main']

#: Percentiles reported for the position errors.
PERCENTILES = (5, 50, 95)


@dataclass
class CampaignDesign:
    """What every run needs: the nominal mission's reference and certified design."""

    reference: Reference
    controller: tsfuzzy.PDCController | list   # or one per reference segment (flown so)
    params: AUVParameters
    Q: np.ndarray
    R: np.ndarray
    timepts: np.ndarray
    simulation: dict
    error_box: dict
    campaign: dict
    nominal: dict


def prepare(cfg: dict | None = None, log=print) -> CampaignDesign:
    """Design and fly the nominal mission once; the design every run will use.

    Examples
    --------
    >>> cfg = load_config()
    >>> sorted(cfg['campaign'])[:3]
    ['current_direction_deg', 'current_speed', 'damping_scale']
    """

    cfg = load_config() if cfg is None else cfg
    result = run_mission(cfg, log=log)
    nominal = summary(result)
    d = cfg['design']
    scheduled = result.segments_flown
    return CampaignDesign(
        reference=result.reference,
        controller=result.segments.controllers if scheduled else result.controller,
        params=result.params,
        Q=weight_matrix(d['Q']), R=weight_matrix(d['R']), timepts=result.timepts,
        simulation=dict(cfg['simulation']), error_box=result.error_box,
        campaign=dict(cfg['campaign']),
        nominal={'verdict': nominal['verdict'], 'eta': nominal['lmi']['eta'],
                 'final_position_error_m': nominal['tracking']['final_position_error_m'],
                 'design': 'robust' if d['robust'] else
                 'one per reference segment' if scheduled else 'nominal',
                 'proof': nominal['sizing']['proof']})


def sample_conditions(camp: dict, rng: np.random.Generator) -> dict:
    """One run's conditions drawn from the ``[campaign]`` ranges.

    Examples
    --------
    >>> s = sample_conditions(load_config()['campaign'], np.random.default_rng(0))
    >>> sorted(s)
    ['current_direction_deg', 'current_speed', 'damping_scale', 'initial_error', \
'mass_scale', 'noise_seed']
    """
    return {
        'mass_scale': rng.uniform(*camp['mass_scale'], size=3).tolist(),
        'damping_scale': rng.uniform(*camp['damping_scale'], size=3).tolist(),
        'current_speed': float(rng.uniform(*camp['current_speed'])),
        'current_direction_deg': float(rng.uniform(*camp['current_direction_deg'])),
        'initial_error': rng.uniform(camp['initial_error_low'],
                                     camp['initial_error_high']).tolist(),
        'noise_seed': int(rng.integers(2 ** 31)),
    }


#: A campaign's plant differs from the design model (masses, damping, current, noise), which
#: the a-priori proof (:mod:`auv_example.guarantee`) does not cover: a run is at best
#: certified a posteriori.
NOT_PROVEN = MissionGuarantee(np.nan, np.empty(0), np.empty(0), False,
                              "the simulated plant differs from the design model")


def run_one(design: CampaignDesign, sample: dict, index: int = 0) -> dict:
    """Fly the design once under the sampled conditions; the run's record."""
    p, ref = design.params, design.reference
    plant = p.scaled(sample['mass_scale'], sample['damping_scale'])
    current = OceanCurrent(sample['current_speed'], np.deg2rad(sample['current_direction_deg']))
    noise = _noise(design, sample['noise_seed'])
    e0 = np.array(sample['initial_error'], dtype=float)
    e0[2] = np.deg2rad(e0[2])
    x0 = np.concatenate([initial_state(e0, ref.at(0.0)), [0.0]])
    sim, t = design.simulation, design.timepts
    resp = tsfuzzy.simulate(
        closed_loop(ref, design.controller, p, design.Q, design.R, plant, current, noise), t,
        x0, breakpoints=ref.breakpoints[1:-1], method=sim['method'], rtol=sim['rtol'],
        atol=sim['atol'])
    refd = ref.at(t)
    errors = tracking_error(resp.states[:6], refd)
    seen = errors if noise is None else tracking_error(resp.states[:6] + noise(t), refd)
    commanded = commanded_thrust(design.controller, refd, seen, p,
                                 segment_index(ref.breakpoints, t))
    applied = saturate(commanded, plant)
    saturated = saturated_seconds(commanded, plant, t)
    inside = in_box(errors, design.error_box)
    verdict, _ = mission_verdict(NOT_PROVEN, inside, saturated)
    pos = np.hypot(errors[0], errors[1])
    can_fly, own_peaks = flyable(ref, plant)
    return {
        'index': index, 'sample': sample,
        'final_position_error_m': float(pos[-1]),
        'rms_position_error_m': float(np.sqrt(np.mean(pos ** 2))),
        'max_position_error_m': float(np.max(pos)),
        'error_box_respected': inside, 'verdict': verdict,
        'converged': converged(errors, e0),
        'peak_Fu_N': float(np.max(np.abs(applied[0]))),
        'peak_Fr_Nm': float(np.max(np.abs(applied[1]))),
        'peak_commanded_Fu_N': float(np.max(np.abs(commanded[0]))),
        'peak_commanded_Fr_Nm': float(np.max(np.abs(commanded[1]))),
        'saturated_Fu_s': saturated[0], 'saturated_Fr_s': saturated[1],
        'flyable': can_fly, 'own_feedforward_peak_Fu_N': float(own_peaks[0]),
        'own_feedforward_peak_Fr_Nm': float(own_peaks[1]),
        'worker': worker_name(),
        'track': resp.states[:2, ::max(1, len(t) // 400)].tolist(),
    }


def run_campaign(cfg: dict | None = None, runs: int = 20, seed: int = 0,
                 scheduler: str | None = None, workers: int | None = None, log=print,
                 progress: bool = True, design: CampaignDesign | None = None) -> dict:
    """The whole campaign: design once, ``runs`` missions on an executor.

    Parameters
    ----------
    cfg : dict, optional
        Configuration (:func:`~auv_example.config.load_config`).
    runs : int
        Number of simulated missions.
    seed : int
        Seed of ``numpy.random.SeedSequence``; the same seed gives the same
        samples and results on any executor.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); default a local
        process pool.
    workers : int, optional
        Processes of the local pool (default: the CPUs).
    log : callable
        Progress messages.
    progress : bool
        A progress bar on stderr.
    design : CampaignDesign, optional
        A design from :func:`prepare` (made here otherwise).

    Returns
    -------
    dict
        ``runs`` (records by index), ``summary`` and ``timing`` (``design_s`` is
        None when the design was given).
    """
    if runs < 1:
        raise ValueError(f"--runs must be at least 1, got {runs}")
    cfg = load_config() if cfg is None else cfg
    t0 = time.perf_counter()
    made = design is None
    design = prepare(cfg, log=lambda *a: None) if made else design
    t1 = time.perf_counter()
    law = f"{len(design.controller)} PDC designs" if isinstance(design.controller, list) \
        else design.controller
    log(f"design ({design.nominal.get('design', 'nominal')}): {law}; nominal "
        f"verdict {design.nominal['verdict']}")
    samples = [sample_conditions(design.campaign, np.random.default_rng(s))
               for s in np.random.SeedSequence(seed).spawn(runs)]
    records = []
    with task_executor(scheduler, workers, CONNECT_TIMEOUT) as (executor, shared):
        futures = [executor.submit(run_one, shared(design), s, i) for i, s in enumerate(samples)]
        for done, fut in enumerate(as_completed(futures), start=1):
            records.append(fut.result())
            if progress:
                _progress(done, runs)
    records.sort(key=lambda r: r['index'])
    t2 = time.perf_counter()
    return {'runs': records, 'summary': campaign_summary(records),
            'timing': {'design_s': t1 - t0 if made else None, 'runs_s': t2 - t1,
                       'runs_per_second': runs / (t2 - t1)},
            'seed': seed, 'scheduler': scheduler or 'local process pool',
            'nominal': design.nominal}


def campaign_summary(records: list) -> dict:
    """Shares (certified, converged, ...) and percentiles of the errors.

    ``share_flyable`` is the share of runs whose vehicle can fly the mission within its
    thrust limits (:func:`~auv_example.actuators.flyable`), ``share_certified_of_flyable``
    the certified share among them (None without such runs).

    Examples
    --------
    >>> r = {'verdict': 'certified a posteriori', 'converged': True,
    ...      'error_box_respected': True, 'saturated_Fu_s': 0.0, 'saturated_Fr_s': 0.0,
    ...      'final_position_error_m': 0.1, 'rms_position_error_m': 0.5,
    ...      'max_position_error_m': 4.0, 'flyable': True}
    >>> campaign_summary([r])['share_certified']
    1.0
    """
    n = len(records)

    def share(pred) -> float:
        return sum(1 for r in records if pred(r)) / n

    out = {'runs': n,
           'share_certified': share(lambda r: r['verdict'].startswith('certified')),
           'share_converged': share(lambda r: r['converged']),
           'share_error_box_respected': share(lambda r: r['error_box_respected']),
           'share_saturated': share(lambda r: r['saturated_Fu_s'] + r['saturated_Fr_s'] > 0),
           'share_flyable': share(lambda r: r['flyable'])}
    able = [r for r in records if r['flyable']]
    out['share_certified_of_flyable'] = sum(
        1 for r in able if r['verdict'].startswith('certified')) / len(able) if able else None
    for key in ('final_position_error_m', 'rms_position_error_m', 'max_position_error_m'):
        vals = np.array([r[key] for r in records])
        out[key] = {f"p{q}": float(np.percentile(vals, q)) for q in PERCENTILES}
    return out


def write_campaign(result: dict, out: str | Path, design: CampaignDesign | None = None) -> None:
    """``campaign.json``, ``campaign.csv`` and the three figures into `out`."""
    import matplotlib.pyplot as plt

    from .figures import campaign_figures

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    slim = dict(result, runs=[{k: v for k, v in r.items() if k != 'track'}
                              for r in result['runs']])
    (out / 'campaign.json').write_text(json.dumps(slim, indent=1))
    flat = [_flatten(r) for r in slim['runs']]
    with open(out / 'campaign.csv', 'w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=list(flat[0]))
        writer.writeheader()
        writer.writerows(flat)
    for name, fig in campaign_figures(result, design).items():
        fig.savefig(out / f"{name}.png", dpi=110)
        plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(
        prog="python -m auv_example.campaign",
        description="Monte Carlo robustness of the certified AUV design: parameter mismatch, "
                    "ocean current, initial errors, measurement noise.",
        epilog="Ranges: the [campaign] table of the mission file (auv_example/mission.toml "
               "documents it). Exit code 2 on bad input, 0 otherwise.")
    parser.add_argument('--runs', type=int, default=20, help="simulated missions (default 20)")
    parser.add_argument('--seed', type=int, default=0, help="random seed (default 0)")
    parser.add_argument('--config', help="TOML mission file (default: embedded mission)")
    parser.add_argument('--scheduler', help="Dask scheduler address (default: local processes)")
    parser.add_argument('--workers', type=int, help="local processes (default: the CPUs)")
    parser.add_argument('--out', default='results/campaign', help="output directory")
    args = parser.parse_args(argv)
    try:
        out = output_dir(args.out, create=False)
        cfg = load_config(args.config)
        t0 = time.perf_counter()
        design = prepare(cfg, log=lambda *a: None)
        made = time.perf_counter() - t0
        result = run_campaign(cfg, args.runs, args.seed, args.scheduler, args.workers,
                              design=design)
        result['timing']['design_s'] = made
        write_campaign(result, out, design)
    except (ValueError, OSError, ImportError, tsfuzzy.CertificateError) as err:
        return fail(err)
    s, tm = result['summary'], result['timing']
    print(f"{s['runs']} runs in {tm['runs_s']:.1f} s ({tm['runs_per_second']:.2f} runs/s, "
          f"{result['scheduler']}): certified {s['share_certified']:.0%}, converged "
          f"{s['share_converged']:.0%}, saturated {s['share_saturated']:.0%}; "
          f"{s['share_flyable']:.0%} of the vehicles can fly the mission within their thrust "
          f"limits{_of_flyable(s)}; final position "
          f"error median {s['final_position_error_m']['p50']:.3g} m, p95 "
          f"{s['final_position_error_m']['p95']:.3g} m -> {args.out}/")
    return 0


#
# Private helpers
#

def _noise(design: CampaignDesign, seed: int):
    """Measurement noise ``n(t)`` (6,) or (6, N): independent normal samples every
    ``noise_dt`` seconds, linearly interpolated (None if all deviations are 0)."""
    std = np.array(design.campaign['noise_std'], dtype=float)
    if not np.any(std):
        return None
    std[2] = np.deg2rad(std[2])
    step = float(design.campaign['noise_dt'])
    grid = np.arange(0.0, design.reference.duration + 2 * step, step)
    vals = np.random.default_rng(seed).normal(size=(6, grid.size)) * std[:, None]

    def noise(t):
        return np.array([np.interp(t, grid, v) for v in vals])
    return noise


def _of_flyable(s: dict) -> str:
    share = s['share_certified_of_flyable']
    return "" if share is None or s['share_flyable'] == 1 else f" ({share:.0%} of them certified)"


def _progress(done: int, total: int) -> None:
    width = 30
    filled = int(width * done / total)
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _flatten(record: dict) -> dict:
    out = {}
    for key, val in record.items():
        if key == 'sample':
            for k, v in val.items():
                if isinstance(v, list):
                    out.update({f"{k}_{i}": x for i, x in enumerate(v)})
                else:
                    out[k] = v
        else:
            out[key] = val
    return out


if __name__ == '__main__':
    sys.exit(main())
