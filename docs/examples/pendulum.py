"""Inverted pendulum: from a sympy model to a certified, simulated TS-PDC loop.

The cart-free inverted pendulum ``x1' = x2``, ``x2' = (g/l) sin x1 - b x2 + u``
is written as ``xdot = A(x) x + B u`` with the premise ``sin(x1)/x1`` (exact at
0), bounded on ``|x1| <= 1.2`` rad.  A PDC controller with a decay rate and a
guaranteed cost is synthesised and certified, its certified region computed,
and the closed loop simulated with python-control from a state inside it.
"""

import os
import sys
import warnings

import control
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

import tsfuzzy  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TSFUZZY_EXAMPLES_OUT", ".")
os.makedirs(out, exist_ok=True)

# 1. the model in sympy and its exact TS representation
x1, x2 = sp.symbols('x1 x2')
g_over_l, b = 9.81, 0.5
A = sp.Matrix([[0, 1], [g_over_l * sp.sin(x1) / x1, -b]])
B = sp.Matrix([[0], [1]])
ts = tsfuzzy.tssys(A, B, [x1, x2], ['u'], {x1: (-1.2, 1.2)}, name='pendulum')
print(ts)
print("exactness:", ts.check_exact())

# 2. certified synthesis: decay rate and guaranteed cost from x0
x0 = np.array([0.3, 0.0])
criteria = (tsfuzzy.DecayRate(0.5),
            tsfuzzy.GuaranteedCost(np.diag([1.0, 0.1]), np.eye(1), x0))
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    plain = tsfuzzy.pdc(ts, *criteria)
print(plain)
print("warning:", caught[0].message)      # x0 lies outside the certified region
# a larger certified region by design: make it contain x0
# (the cost bound grows a little)
ctrl = tsfuzzy.pdc(ts, *criteria, tsfuzzy.RegionContains(x0, level=2 * plain.eta))
print(ctrl)
print(ctrl.certificate)
region = tsfuzzy.certified_region(ctrl)
print(region, "contains x0:", region.contains(x0))

# 3. simulation with python-control
_, clsys = tsfuzzy.create_pdc_iosystem(ts, ctrl)
timepts = np.linspace(0, 8, 401)
resp = control.input_output_response(clsys, timepts, 0, x0,
                                     solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))
report = tsfuzzy.validity_report(ctrl, timepts, resp.states.T)
print("max premise use", report.max_premise_use, "decay bound respected",
      report.decay_respected)

fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
axes[0].plot(timepts, resp.outputs[0], label="x1 (angle)")
axes[0].plot(timepts, resp.outputs[1], label="x2 (rate)")
axes[0].legend()
axes[1].plot(timepts, resp.outputs[2], 'r', label="u")
axes[1].legend()
axes[2].semilogy(timepts, report.lyapunov, label="V(t)")
axes[2].semilogy(timepts, report.decay_bound, 'k--', label="V(0) exp(-2 alpha t)")
axes[2].legend()
axes[2].set_xlabel("time [s]")
for ax in axes:
    ax.grid(alpha=0.3)
fig.suptitle("Inverted pendulum under certified PDC control")
fig.tight_layout()
fig.savefig(os.path.join(out, "pendulum_response.png"), dpi=90)
fig = tsfuzzy.plot_memberships(ts)
fig.savefig(os.path.join(out, "pendulum_membership.png"), dpi=90)
