"""Cart-pole under a force disturbance: an H-infinity PDC design.

Tanaka & Wang's inverted pendulum on a cart (pole angle x1, rate x2, force u
on the cart), with a disturbance force w entering with u: ``xdot = A(x) x +
B(x) (u + w)``, so ``E_k = B_k`` per rule.  The performance output
``z = (x1, 0.1 u)`` weighs the angle and the control effort.  The design
minimises the certified L2 gain from w to z over the box |x1| <= 1.2 rad,
|x2| <= 3 rad/s, with a pole region keeping the gains moderate; the closed
loop is simulated with python-control under a pulse of disturbance.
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
g, m, M, length = 9.8, 2.0, 8.0, 0.5
a = 1 / (m + M)
den = 4 * length / 3 - a * m * length * sp.cos(x1) ** 2
A = sp.Matrix([[0, 1], [g * sp.sin(x1) / x1 / den,
                        -a * m * length * x2 * sp.sin(2 * x1) / 2 / den]])
B = sp.Matrix([[0], [-a * sp.cos(x1) / den]])
ts = tsfuzzy.tssys(A, B, [x1, x2], ['u'], {x1: (-1.2, 1.2), x2: (-3, 3)},
                   name='cartpole')
print(ts)

hinf = tsfuzzy.HInfinity(E=ts.B, C=[[1.0, 0.0], [0.0, 0.0]], D=[[0.0], [0.1]])
ctrl = tsfuzzy.pdc(ts, hinf, tsfuzzy.PoleRegion(alpha=0.5, radius=30.0))
print(ctrl)
print(f"certified L2 gain w -> z: gamma = {ctrl.gamma:.4g}")

# the nonlinear plant with the disturbance as an input
def cartpole(t, x, u, params):
    th, om = x
    force = u[0] + u[1]
    d = 4 * length / 3 - a * m * length * np.cos(th) ** 2
    return [om, (g * np.sin(th) - a * m * length * om ** 2 * np.sin(2 * th) / 2
                 - a * np.cos(th) * force) / d]


plant = control.nlsys(cartpole, None, states=['x1', 'x2'], inputs=['u', 'w'],
                      outputs=['x1', 'x2'], name='plant')
pdc_sys = ctrl.iosys(name='pdc')
loop = control.interconnect([plant, pdc_sys], inplist=['plant.w'], inputs=['w'],
                            outlist=['plant.x1', 'plant.x2', 'pdc.u'],
                            outputs=['x1', 'x2', 'u'], name='loop')
timepts = np.linspace(0, 6, 601)
w = np.where((timepts > 0.5) & (timepts < 1.0), 40.0, 0.0)       # a 40 N pulse
resp = control.input_output_response(loop, timepts, w, [0.2, 0.0])
z2 = np.trapezoid(resp.outputs[0] ** 2 + (0.1 * resp.outputs[2]) ** 2, timepts)
w2 = np.trapezoid(w ** 2, timepts)
print(f"simulated: |x1| <= {np.max(np.abs(resp.outputs[0])):.3f} rad (box 1.2), "
      f"peak |u| = {np.max(np.abs(resp.outputs[2])):.1f} N")
print(f"energy ratio from the pulse (x0 != 0 adds V(x0)): |z|_2 / |w|_2 = "
      f"{np.sqrt(z2 / w2):.3g}; bound sqrt(gamma^2 + V(x0) / |w|^2) = "
      f"{np.sqrt(ctrl.gamma ** 2 + float(ctrl.lyapunov([0.2, 0.0])) / w2):.3g}")

fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
for ax, sig, label in zip(axes, (resp.outputs[0], resp.outputs[2], w),
                          ("pole angle x1 [rad]", "force u [N]", "disturbance w [N]"),
                          strict=True):
    ax.plot(timepts, sig)
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
axes[-1].set_xlabel("time [s]")
axes[0].set_title(f"H-infinity PDC, certified gamma = {ctrl.gamma:.3g}")
fig.tight_layout()
fig.savefig(os.path.join(out, "cartpole_hinf.png"), dpi=110)
