"""Observer-based output feedback: only the pendulum angle is measured.

The pendulum ``x1' = x2``, ``x2' = 9.81 sin x1 - 0.5 x2 + u`` with ``y = x1``:
the premise ``sin(x1)/x1`` depends on the measured state only, so a fuzzy
observer (:func:`tsfuzzy.observer`, here with a decay rate of 3 for the
estimation error) and a PDC controller designed separately combine into a
stable loop (separation principle, Tanaka & Wang Thm. 3.3).
:func:`tsfuzzy.output_feedback` returns the dynamic controller as a
python-control system; the estimation error's Lyapunov function is checked
against its certified decay on the simulated nonlinear plant.
"""

import os
import sys

import control
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

import tsfuzzy  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TSFUZZY_EXAMPLES_OUT", ".")
os.makedirs(out, exist_ok=True)

x1, x2 = sp.symbols('x1 x2')
A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1.0, 1.0)},
                   name='pendulum')
ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
obs = tsfuzzy.observer(ts, [[1.0, 0.0]], tsfuzzy.DecayRate(3.0))
print(ctrl)
print(obs)
print("observer gains L_k:", np.round(obs.gains[:, :, 0], 3).tolist())

K = tsfuzzy.output_feedback(ts, ctrl, obs, name='K')
print(f"K: inputs {K.input_labels}, states {K.state_labels}, outputs {K.output_labels}")


def pendulum(t, x, u, params):
    return [x[1], 9.81 * np.sin(x[0]) - 0.5 * x[1] + u[0]]


plant = control.nlsys(pendulum, None, states=['x1', 'x2'], inputs=['u'],
                      outputs=['x1', 'x2'], name='plant')
loop = control.interconnect([plant, K],
                            connections=[['plant.u', 'K.u'], ['K.x1', 'plant.x1']],
                            outlist=['plant.x1', 'plant.x2', 'K.u'],
                            outputs=['x1', 'x2', 'u'], name='loop')
timepts = np.linspace(0, 5, 501)
resp = control.input_output_response(loop, timepts, 0, [0.5, 0.0, 0.0, 0.0],
                                     solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-11))
x, xhat = resp.states[:2], resp.states[2:]
e = x - xhat
V = np.einsum('it,ij,jt->t', e, obs.P, e)
bound = V[0] * np.exp(-2 * obs.alpha * timepts)
ok = bool(np.all(V <= bound * 1.000001))
print(f"V(e(t)) <= V(e0) exp(-2 alpha t) on the whole run: {ok}")
print(f"final state {np.round(x[:, -1], 5).tolist()}, "
      f"max |x1| = {np.max(np.abs(x[0])):.3f}")

fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
axes[0].plot(timepts, x[1], label="x2 (not measured)")
axes[0].plot(timepts, xhat[1], "--", label="estimate of x2")
axes[0].plot(timepts, x[0], label="x1 = y (measured)")
axes[0].set_ylabel("state")
axes[0].legend()
axes[1].semilogy(timepts, V, label="V(e) = e'Pe")
axes[1].semilogy(timepts, bound, "k:", label="certified bound V(e0) exp(-2 alpha t)")
axes[1].set_ylabel("estimation error")
axes[1].set_xlabel("time [s]")
axes[1].legend()
for ax in axes:
    ax.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(out, "output_feedback.png"), dpi=110)
