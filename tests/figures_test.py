"""What a reader needs on the figures: labels, colour bars, legends (checked on the
matplotlib objects, since a test cannot look at the picture)."""

import numpy as np
import pytest
import sympy as sp

import tsfuzzy


@pytest.fixture(scope="module")
def designed():
    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1.0, 1.0)})
    return ts, tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))


def test_eigenvalue_figure_has_a_rule_colour_bar_and_labelled_axes(designed):
    fig = tsfuzzy.plot_eigenvalues(designed[1])
    ax_eig, ax_p, bar = fig.axes
    assert bar.get_ylabel() == "rule k"
    assert ax_p.get_ylabel() == "eigenvalue of P" and "ascending" in ax_p.get_xlabel()
    assert "-alpha" in ax_eig.get_legend().get_texts()[0].get_text()
    # each point coloured by its rule: rule k's points are numpy's eigenvalues of A_k - B_k F_k
    ts, ctrl = designed
    (points,) = ax_eig.collections
    rules = np.asarray(points.get_array())
    assert sorted(set(rules.tolist())) == list(range(ts.nrules))
    xy = points.get_offsets()
    for k in range(ts.nrules):
        want = np.linalg.eigvals(ts.A[k] - ts.B[k] @ ctrl.gains[k])
        np.testing.assert_allclose(np.sort_complex(xy[rules == k, 0] + 1j * xy[rules == k, 1]),
                                   np.sort_complex(want), atol=1e-9)


def test_segment_eigenvalue_figure_draws_every_segments_vertices_and_p(designed):
    from auv_example.figures import plot_segment_eigenvalues
    ts, fast = designed
    slow = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.1))
    fig = plot_segment_eigenvalues([slow, fast], [0.1, 0.5])
    ax_eig, ax_p = fig.axes
    assert ax_eig.get_xlabel() == "Re" and ax_p.get_ylabel() == "eigenvalue of P_k"
    texts = [t.get_text() for t in ax_eig.get_legend().get_texts()]
    assert texts[:2] == ["segment 0, decay 0.1", "segment 1, decay 0.5"]
    assert ax_eig.lines[0].get_xdata()[0] == pytest.approx(-0.1)     # the slowest rate
    for k, (ctrl, points, line) in enumerate(zip([slow, fast], ax_eig.collections,
                                                 ax_p.lines, strict=True)):
        want = np.concatenate([np.linalg.eigvals(ts.A[i] - ts.B[i] @ ctrl.gains[i])
                               for i in range(ts.nrules)])
        xy = points.get_offsets()
        np.testing.assert_allclose(np.sort_complex(xy[:, 0] + 1j * xy[:, 1]),
                                   np.sort_complex(want), atol=1e-9, err_msg=f"segment {k}")
        np.testing.assert_allclose(line.get_ydata(), np.linalg.eigvalsh(ctrl.P), rtol=1e-12)
    with pytest.raises(ValueError, match="one decay rate per segment design: 2 designs, 1"):
        plot_segment_eigenvalues([slow, fast], [0.1])


def test_discrete_eigenvalues_are_drawn_against_the_unit_circle():
    ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.1, 0.1], [0.0, 0.9]]]),
                                        np.array([[0.0], [1.0]]), [], dt=0.1)
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.Stability())
    fig = tsfuzzy.plot_eigenvalues(ctrl)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "unit circle" in texts


def test_premises_and_memberships_name_their_expressions_and_signals(designed):
    ts = designed[0]
    z = ts.premise_values(np.array([[0.1, 0.0], [0.2, 0.1]]))
    fig = tsfuzzy.plot_premises(ts, [0.0, 1.0], z)
    assert fig.axes[0].get_ylabel() == "z1 = sin(x1)/x1"
    fig = tsfuzzy.plot_memberships(ts)
    assert fig.axes[0].get_xlabel().startswith("x1")       # against the state itself
    x = fig.axes[0].get_lines()[0].get_xdata()
    assert x.min() == pytest.approx(-1.0) and x.max() == pytest.approx(1.0)


def test_weights_figure_labels_every_curve_it_draws():
    rng = np.random.default_rng(0)
    w = rng.dirichlet(np.ones(32), size=50)
    fig = tsfuzzy.plot_weights(np.arange(50.0), w, max_legend=8)
    curves = fig.axes[0].get_lines()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert len(curves) == len(labels) == 8 and all(lab.startswith("rule ") for lab in labels)
    assert "8 rules with the largest peak weight" in fig.axes[0].get_title()


def test_lyapunov_label_is_the_callers(designed):
    fig = tsfuzzy.plot_lyapunov(np.arange(3.0), np.array([1.0, 0.5, 0.2]), 0.1,
                                label="V = e'Pe")
    assert fig.axes[0].get_legend().get_texts()[0].get_text() == "V = e'Pe"
    fig = tsfuzzy.plot_lyapunov(np.arange(3.0), np.array([1.0, 0.5, 0.2]))
    assert fig.axes[0].get_legend().get_texts()[0].get_text() == "V = x'Px"


def test_auv_track_figure_explains_its_arrows():
    from auv_example.dubins import plan
    from auv_example.figures import plot_track

    wp = np.array([[0.0, 0.0, 0.0], [300.0, 100.0, 1.0]])
    samples = plan(wp, [50.0]).sample(1.0)
    fig = plot_track(samples, samples[:, 1:3].T, wp)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "waypoint headings" in texts
