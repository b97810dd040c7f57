"""Which relaxation stabilises what: Tanaka & Wang's benchmark family.

Two rules, ``A1 = [[2, -10], [1, 0]]``, ``A2 = [[a, -10], [1, 0]]``,
``B1 = [1, 0]'``, ``B2 = [b, 0]'``.  For each point of a grid of (a, b) we
ask whether the PDC LMIs with a decay rate of 0.5 are feasible under the
"pairwise" (Tanaka-Wang) and the "tuan2001" relaxations, and plot the
feasible sets: tuan2001's contains pairwise's.
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import tsfuzzy  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TSFUZZY_EXAMPLES_OUT", ".")
os.makedirs(out, exist_ok=True)


def model(a, b):
    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[a, -10.0], [1.0, 0.0]]])
    B = np.array([[[1.0], [0.0]], [[b], [0.0]]])
    return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])


def feasible(ts, relaxation):
    try:
        tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5), relaxation=relaxation, hints=False)
        return True
    except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
        return False


avals = np.linspace(-20, 20, 15)
bvals = np.linspace(-3, 3, 15)
result = {rel: np.zeros((bvals.size, avals.size), bool)
          for rel in ('pairwise', 'tuan2001')}
for i, b in enumerate(bvals):
    for j, a in enumerate(avals):
        ts = model(a, b)
        for rel in result:
            result[rel][i, j] = feasible(ts, rel)
for rel, ok in result.items():
    print(f"{rel}: {ok.sum()} of {ok.size} grid points stabilised")
assert np.all(result['tuan2001'] | ~result['pairwise'])

fig, ax = plt.subplots(figsize=(7, 5))
A_, B_ = np.meshgrid(avals, bvals)
ax.scatter(A_[result['tuan2001']], B_[result['tuan2001']], s=90, marker='s',
           facecolors='none', edgecolors='tab:blue', label="tuan2001")
ax.scatter(A_[result['pairwise']], B_[result['pairwise']], s=25, color='tab:red',
           label="pairwise (Tanaka-Wang)")
ax.set_xlabel("a")
ax.set_ylabel("b")
ax.set_title("Feasible PDC designs (decay rate 0.5) by relaxation")
ax.legend(loc='lower right', framealpha=0.9)
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(out, "relaxations.png"), dpi=90)
