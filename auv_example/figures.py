# figures.py - the AUV mission's figures (the paper's Figs. 1-10)
"""Figures of the AUV mission, one function per figure, each returning the figure.

Figures 5 and 7-10 are tsfuzzy's generic plots; this module adds the
vehicle-specific ones and :func:`mission_figures`, which makes all ten.

"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

import tsfuzzy

__all__ = ['plot_reference_states', 'plot_reference_thrusts', 'plot_track', 'plot_controls',
           'plot_tracking_error', 'plot_segment_eigenvalues', 'mission_figures', 'FIGURE_NAMES',
           'plot_campaign_tracks',
           'plot_campaign_ecdf', 'plot_error_vs_current', 'campaign_figures', 'premise_labels',
           'UNITS']

FIGURE_NAMES = ('fig01_reference_states', 'fig02_reference_thrusts', 'fig03_track',
                'fig04_controls', 'fig05_eigenvalues', 'fig06_tracking_error',
                'fig07_premises', 'fig08_weights', 'fig09_lyapunov', 'fig10_membership')


def _marks(ax, breakpoints):
    for t in breakpoints:
        ax.axvline(t, color='0.85', lw=0.5, zorder=0)


def _six_panels(timepts, rows, labels, title, breakpoints=(), bounds=None) -> Figure:
    """A 3 x 2 grid of time series (column-wise), with optional horizontal bounds."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 7), sharex=True)
    bounds = bounds or [None] * len(labels)
    for ax, y, lab, bnd in zip(axes.T.ravel(), rows, labels, bounds, strict=True):
        ax.plot(timepts, y, lw=1.1)
        for b in bnd or ():
            ax.axhline(b, color='r', ls='--', lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        _marks(ax, breakpoints)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_reference_states(timepts, ref_states, breakpoints=()) -> Figure:
    """Fig. 1: reference states ``x_d, y_d, psi_d, u_d, v_d, r_d`` over time."""
    labels = ['x_d [m]', 'y_d [m]', 'psi_d [rad]', 'u_d [m/s]', 'v_d [m/s]', 'r_d [rad/s]']
    return _six_panels(timepts, ref_states, labels, "Reference states along the Dubins mission",
                       breakpoints)


def plot_reference_thrusts(timepts, thrusts, breakpoints=()) -> Figure:
    """Fig. 2: reference thrusts ``Fu_d``, ``Fr_d`` (Eq. 6)."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for ax, y, lab in zip(axes, thrusts, ['Fu_d [N]', 'Fr_d [N m]'], strict=True):
        ax.plot(timepts, y, lw=1.2)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        _marks(ax, breakpoints)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Reference thrusts")
    fig.tight_layout()
    return fig


def plot_track(path_samples, vehicle_xy, waypoints) -> Figure:
    """Fig. 3: planned track versus the vehicle's track in the x-y plane."""
    span = np.ptp(path_samples[:, 2]) / max(np.ptp(path_samples[:, 1]), 1e-9)
    fig, ax = plt.subplots(figsize=(10, float(np.clip(10 * span, 3.0, 9.0)) + 1.0))
    ax.plot(path_samples[:, 1], path_samples[:, 2], 'b-', lw=1.5, label="planned (Dubins)")
    ax.plot(vehicle_xy[0], vehicle_xy[1], 'r--', lw=1.2, label="vehicle")
    wp = np.asarray(waypoints)
    ax.plot(wp[:, 0], wp[:, 1], 'ko', ms=5, label="waypoints")
    L = 0.04 * max(np.ptp(path_samples[:, 1]), np.ptp(path_samples[:, 2]), 1.0)
    ax.quiver(wp[:, 0], wp[:, 1], np.cos(wp[:, 2]), np.sin(wp[:, 2]), angles='xy',
              scale_units='xy', scale=1.0 / L, width=0.004, color='k',
              label="waypoint headings")
    ax.plot(*vehicle_xy[:, 0], 'r^', ms=7, label="vehicle start")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    pad = 0.05 * max(np.ptp(path_samples[:, 1]), np.ptp(path_samples[:, 2]), 1.0)
    ax.set_xlim(min(path_samples[:, 1].min(), vehicle_xy[0].min()) - pad,
                max(path_samples[:, 1].max(), vehicle_xy[0].max()) + pad)
    ax.set_ylim(min(path_samples[:, 2].min(), vehicle_xy[1].min()) - pad,
                max(path_samples[:, 2].max(), vehicle_xy[1].max()) + pad)
    ax.set_aspect('equal', adjustable='box')
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Planned track and vehicle track")
    fig.tight_layout()
    return fig


def plot_controls(timepts, total, feedforward, limits, breakpoints=(),
                  commanded=None) -> Figure:
    """Fig. 4: applied control ``(Fu, Fr)`` against the feed-forward, the command before
    saturation (where it differs) and both actuator limits; the whole command is shown."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    commanded = total if commanded is None else commanded
    for ax, y, yc, yff, lim, lab in zip(axes, total, commanded, feedforward, limits,
                                        ['Fu [N]', 'Fr [N m]'], strict=True):
        if np.any(np.abs(yc - y) > 0):
            ax.plot(timepts, yc, color='orange', lw=0.8, label="commanded (before saturation)")
        ax.plot(timepts, y, 'r', lw=1.0, label="applied")
        ax.plot(timepts, yff, 'b--', lw=1.0, label="feed-forward (reference)")
        ax.axhline(lim, color='k', ls=':', lw=0.8, label="actuator limits")
        ax.axhline(-lim, color='k', ls=':', lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        _marks(ax, breakpoints)
        span = 1.1 * max(np.max(np.abs(yc)), np.max(np.abs(yff)), lim)
        ax.set_ylim(-span, span)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Control effort")
    fig.tight_layout()
    return fig


#: Units of the error states and scheduling signals the AUV premises are written in.
UNITS = {'re': 'rad/s', 'ue': 'm/s', 've': 'm/s', 'psie': 'rad', 'xe': 'm', 'ye': 'm',
         'u_d': 'm/s', 'v_d': 'm/s', 'r_d': 'rad/s'}


def premise_labels(ts) -> list[str]:
    """``z_i = <expression>`` of the AUV premises, with the units of a lone symbol.

    Examples
    --------
    >>> from auv_example.tracking import error_tssystem
    >>> premise_labels(error_tssystem())[3]
    'z4 = r_d [rad/s]'
    """
    out = []
    for i, p in enumerate(ts.premises):
        unit = UNITS.get(str(p.expr)) if len(p.symbols) == 1 and p.expr.is_Symbol else None
        text = f"z{i + 1} = {p.expr}" + (f" [{unit}]" if unit else "")
        out.append(text if len(text) <= 45 else text[:42] + "...")
    return out


def plot_tracking_error(timepts, e, box, breakpoints=()) -> Figure:
    """Fig. 6: tracking error ``e(t)`` with the bounds of the error box."""
    labels = ['xe [m]', 'ye [m]', 'psie [rad]', 'ue [m/s]', 've [m/s]', 're [rad/s]']
    names = ['xe', 'ye', 'psie', 'ue', 've', 're']
    return _six_panels(timepts, e, labels, "Tracking error (dashed: validity box of the TS model)",
                       breakpoints, [box.get(k) for k in names])


def plot_segment_eigenvalues(controllers, rates) -> Figure:
    """Fig. 5 of a segment-scheduled mission: the closed-loop eigenvalues of every segment's
    vertices ``A_k - B_k F_k`` against its decay rate, and the eigenvalues of its ``P_k``.

    Parameters
    ----------
    controllers : sequence of tsfuzzy.PDCController
        One design per segment (:class:`~auv_example.segments.SegmentProof`).
    rates : array_like
        The decay rate of each segment.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from auv_example.tracking import error_tssystem
    >>> ts = error_tssystem(error_box={'re': (-0.3, 0.3), 'ue': (-1.0, 1.0),
    ...                                'psie': (-0.6, 0.6)})
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.05))
    >>> len(plot_segment_eigenvalues([ctrl, ctrl], [0.05, 0.05]).axes)
    2
    """
    if len(controllers) != len(rates) or not len(controllers):
        raise ValueError(f"one decay rate per segment design: {len(controllers)} designs, "
                         f"{len(rates)} rates")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = plt.get_cmap('viridis')(np.linspace(0, 1, len(controllers)))
    evs = [np.linalg.eigvals(c.vertex_closed_loops()) for c in controllers]
    for k, (ctrl, ev, a, colour) in enumerate(zip(controllers, evs, rates, colours,
                                                  strict=True)):
        ax1.scatter(ev.real.ravel(), ev.imag.ravel(), s=8, color=colour,
                    label=f"segment {k}, decay {a:g}" if len(controllers) <= 8 else None)
        ax2.semilogy(np.arange(1, ctrl.P.shape[0] + 1), np.linalg.eigvalsh(ctrl.P), 'o-',
                     color=colour, lw=0.8, ms=3)
    ax1.axvline(-float(np.min(rates)), color='r', ls='--', lw=0.8,
                label=f"-(slowest decay rate) = {-float(np.min(rates)):g}")
    ax1.set_xlabel("Re")
    ax1.set_ylabel("Im")
    ax1.set_title(f"vertex eigenvalues of {len(controllers)} segment designs "
                  f"(rightmost {max(float(ev.real.max()) for ev in evs):.3g})")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    ax2.set_xlabel("eigenvalue number (ascending)")
    ax2.set_ylabel("eigenvalue of P_k")
    ax2.set_title("Lyapunov matrix of every segment (colour: segment)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def mission_figures(result) -> dict[str, Figure]:
    """All ten figures of a :class:`~auv_example.mission.MissionResult`."""
    r = result
    bp = r.reference.breakpoints[1:-1]
    figs = {
        'fig01_reference_states': plot_reference_states(r.timepts, r.ref_states, bp),
        'fig02_reference_thrusts': plot_reference_thrusts(r.timepts, r.ref_thrusts, bp),
        'fig03_track': plot_track(r.path_samples, r.states[:2], r.waypoints),
        'fig04_controls': plot_controls(r.timepts, r.thrusts, r.ref_thrusts,
                                        [r.params.Fu_max, r.params.Fr_max], bp,
                                        commanded=r.commanded),
        'fig05_eigenvalues': (plot_segment_eigenvalues(r.segments.controllers,
                                                       r.segments.rates)
                              if r.segments_flown else tsfuzzy.plot_eigenvalues(r.controller)),
        'fig06_tracking_error': plot_tracking_error(r.timepts, r.errors, r.error_box, bp),
        'fig07_premises': tsfuzzy.plot_premises(r.ts, r.timepts, r.premises, breakpoints=bp,
                                                labels=premise_labels(r.ts)),
        'fig08_weights': tsfuzzy.plot_weights(r.timepts, r.weights),
        'fig09_lyapunov': _lyapunov_figure(r, bp),
        'fig10_membership': tsfuzzy.plot_memberships(r.ts, labels=premise_labels(r.ts)),
    }
    return figs


def _lyapunov_figure(r, bp) -> Figure:
    """Figure 9: ``V`` of the single design, or ``V_k`` of the segment-scheduled designs with
    the slowest segment's decay bound (a bound on every segment)."""
    if r.segments_flown:
        return tsfuzzy.plot_lyapunov(r.timepts, r.lyapunov, float(r.segments.rates.min()), bp,
                                     label="V_k = e'P_k e (the design of each segment)")
    return tsfuzzy.plot_lyapunov(r.timepts, r.lyapunov, r.controller.alpha, bp,
                                 label="V = e'Pe (tracking error)")


def plot_campaign_tracks(result: dict, path: np.ndarray | None = None) -> Figure:
    """The tube of a campaign's tracks over the planned path (``path``: (N, 2) samples)."""
    fig, ax = plt.subplots(figsize=(9, 6))
    for r in result['runs']:
        x, y = r['track']
        ok = r['verdict'].startswith('certified')
        ax.plot(x, y, color='tab:blue' if ok else 'tab:red', lw=0.6, alpha=0.35)
    if path is not None:
        ax.plot(path[:, 0], path[:, 1], 'k--', lw=1.2, label='planned path')
    ax.plot([], [], color='tab:blue', label='certified runs')
    ax.plot([], [], color='tab:red', label='guarantee lost')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_aspect('equal', adjustable='datalim')
    ax.legend(loc='best')
    s = result['summary']
    ax.set_title(f"{len(result['runs'])} runs: certified {s['share_certified']:.0%}, "
                 f"converged {s['share_converged']:.0%}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_campaign_ecdf(result: dict) -> Figure:
    """Empirical distribution functions of the final and rms position errors."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label in (('final_position_error_m', 'final position error'),
                       ('rms_position_error_m', 'rms position error')):
        vals = np.sort([r[key] for r in result['runs']])
        ax.step(vals, np.arange(1, vals.size + 1) / vals.size, where='post', label=label)
    ax.set_xscale('log')
    return _finish(fig, ax, 'position error [m]', 'share of runs (ECDF)')


def plot_error_vs_current(result: dict) -> Figure:
    """Final and rms position errors against the sampled current speed."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    speed = [r['sample']['current_speed'] for r in result['runs']]
    for key, label, mark in (('final_position_error_m', 'final', 'o'),
                             ('rms_position_error_m', 'rms', 's')):
        ax.semilogy(speed, [r[key] for r in result['runs']], mark, ms=4, alpha=0.7,
                    label=f'{label} position error')
    return _finish(fig, ax, 'ocean current speed [m/s]', 'position error [m]')


def _finish(fig: Figure, ax, xlabel: str, ylabel: str) -> Figure:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    ax.grid(alpha=0.3, which='both')
    fig.tight_layout()
    return fig


def campaign_figures(result: dict, design=None) -> dict[str, Figure]:
    """The campaign's three figures by file name (the path from `design`, if given)."""
    path = None if design is None else design.reference.path.sample(1.0)[:, 1:3]
    return {'campaign_tracks': plot_campaign_tracks(result, path),
            'campaign_ecdf': plot_campaign_ecdf(result),
            'campaign_error_vs_current': plot_error_vs_current(result)}
