# plotting.py - figures of TS models, PDC designs and simulations
"""Plots: one function per figure, each returning a :class:`matplotlib.figure.Figure`.

No function calls ``plt.show()``; save or display the returned figure.

"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ._doc import insert_at_examples

__all__ = ['plot_memberships', 'plot_premises', 'plot_weights', 'plot_eigenvalues',
           'plot_lyapunov']


#: Setup shared by the Examples sections below: a two-rule model, its controller and a
#: simulated closed loop (inserted by the decorator).
_EXAMPLE_SETUP = """    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0]]), [z])
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
    >>> resp = tsfuzzy.simulate_pdc(ts, ctrl, np.linspace(0, 5, 51), [0.5, 0.0])
"""


def _grid(n: int, width: float = 10.0, height: float = 2.2):
    ncol = 1 if n <= 3 else 2
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(width, height * nrow + 0.6), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()[:n]


def plot_memberships(ts, npoints: int = 201, labels=None) -> Figure:
    """Sector membership functions ``w_lo(z)``, ``w_hi(z)`` of every premise.

    Parameters
    ----------
    ts : TSSystem
    npoints : int
        Points per curve.
    labels : list of str, optional
        Premise labels (default ``z1, z2, ...``).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 2))
    >>> import numpy as np
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)), [z])
    >>> len(plot_memberships(ts).axes)
    1

    """
    labels = labels or [f"z{i + 1}" for i in range(len(ts.premises))]
    fig, axes = _grid(len(ts.premises))
    for ax, p, lab in zip(axes, ts.premises, labels, strict=True):
        lo, hi = p.bounds
        z = np.linspace(lo, hi, npoints)
        w_lo, w_hi = p.membership(z)
        ax.plot(z, w_lo, label=f"{lab} at lower bound {lo:.4g}")
        ax.plot(z, w_hi, label=f"{lab} at upper bound {hi:.4g}")
        ax.set_xlabel(f"{lab} = {p.expr}" if len(str(p.expr)) < 40 else lab)
        ax.set_ylabel("membership")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=7, loc='center right')
        ax.grid(alpha=0.3)
    fig.suptitle("Sector-nonlinearity membership functions")
    fig.tight_layout()
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_premises(ts, timepts, z, labels=None, breakpoints=()) -> Figure:
    """Premise values over time with their bounds.

    Parameters
    ----------
    ts : TSSystem
    timepts : array_like, shape (N,)
    z : array_like, shape (N, q)
        Premise values (:meth:`TSSystem.premise_values`).
    labels : list of str, optional
    breakpoints : sequence of float
        Times to mark (e.g. reference junctions).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_premises(ts, resp.time, ts.premise_values(resp.states.T))
    >>> len(fig.axes)
    1

    """
    z = np.asarray(z)
    labels = labels or [f"z{i + 1}" for i in range(len(ts.premises))]
    fig, axes = _grid(len(ts.premises))
    for i, (ax, p, lab) in enumerate(zip(axes, ts.premises, labels, strict=True)):
        ax.plot(timepts, z[:, i], lw=1.2, label=lab)
        for b in p.bounds:
            ax.axhline(b, color='r', ls='--', lw=0.8)
        for t in breakpoints:
            ax.axvline(t, color='0.8', lw=0.5, zorder=0)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Premise variables and their bounds (dashed)")
    fig.tight_layout()
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_weights(timepts, w, max_legend: int = 8) -> Figure:
    """Rule weights ``w_k(t)``: curves and a heat map.

    Parameters
    ----------
    timepts : array_like, shape (N,)
    w : array_like, shape (N, r)
    max_legend : int
        Largest number of rules labelled in the legend.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_weights(resp.time, ts.weights(resp.states.T))
    >>> len(fig.axes)                   # curves, heat map, colour bar
    3

    """
    w = np.asarray(w)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax1.plot(timepts, w, lw=0.8)
    ax1.set_ylabel("weight")
    ax1.grid(alpha=0.3)
    if w.shape[1] <= max_legend:
        ax1.legend([f"rule {k}" for k in range(w.shape[1])], fontsize=7)
    im = ax2.imshow(w.T, aspect='auto', origin='lower', interpolation='nearest',
                    extent=[timepts[0], timepts[-1], -0.5, w.shape[1] - 0.5], cmap='viridis')
    ax2.set_ylabel("rule k")
    ax2.set_xlabel("time [s]")
    fig.colorbar(im, ax=[ax1, ax2], label="weight")
    fig.suptitle("Normalised rule weights")
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_eigenvalues(ctrl) -> Figure:
    """Closed-loop eigenvalues of ``A_k - B_k F_k`` per rule, and eigenvalues of P.

    Parameters
    ----------
    ctrl : PDCController

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> len(plot_eigenvalues(ctrl).axes)
    2

    """
    ts = ctrl.ts
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    cmap = plt.get_cmap('viridis')
    for k in range(ts.nrules):
        ev = np.linalg.eigvals(ts.A[k] - ts.B[k] @ ctrl.gains[k])
        ax1.scatter(ev.real, ev.imag, s=12, color=cmap(k / max(ts.nrules - 1, 1)))
    ax1.axvline(-ctrl.alpha, color='r', ls='--', lw=0.8, label=f"-alpha = {-ctrl.alpha:g}")
    ax1.set_xlabel("Re")
    ax1.set_ylabel("Im")
    ax1.set_title(f"eig(A_k - B_k F_k), {ts.nrules} rules (colour = rule)")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    eigP = np.linalg.eigvalsh(ctrl.P)
    ax2.bar(np.arange(eigP.size), eigP)
    ax2.set_yscale('log')
    ax2.set_xlabel("index")
    ax2.set_title("eigenvalues of P")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_lyapunov(timepts, V, alpha: float = 0.0, breakpoints=()) -> Figure:
    """Lyapunov function ``V(t) = e'Pe`` with the decay bound ``V(t0) exp(-2 alpha t)``.

    The bound restarts at every breakpoint (where the state may jump).

    Parameters
    ----------
    timepts : array_like, shape (N,)
    V : array_like, shape (N,)
    alpha : float
        Certified decay rate.
    breakpoints : sequence of float
        Times where the state may jump.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_lyapunov(resp.time, ctrl.lyapunov(resp.states.T), ctrl.alpha)
    >>> len(fig.axes)
    1

    """
    timepts, V = np.asarray(timepts), np.asarray(V)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.semilogy(timepts, V, label="V(t) = e' P e")
    if alpha > 0:
        cuts = [timepts[0], *[b for b in breakpoints if timepts[0] < b < timepts[-1]],
                timepts[-1]]
        for j, (a, b) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
            sel = (timepts >= a) & (timepts <= b)
            if sel.any():
                t0 = timepts[sel][0]
                ax.semilogy(timepts[sel], V[sel][0] * np.exp(-2 * alpha * (timepts[sel] - t0)),
                            'r--', lw=0.8, label="decay bound" if j == 0 else None)
    for t in breakpoints:
        ax.axvline(t, color='0.8', lw=0.5, zorder=0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("V")
    ax.grid(alpha=0.3, which='both')
    ax.legend()
    ax.set_title("Lyapunov function")
    fig.tight_layout()
    return fig
