"""The documentation builds without warnings and lists every public name."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

import tsfuzzy

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_reference_lists_every_public_name():
    text = (DOCS / "reference.rst").read_text()
    documented = set(re.findall(r"^\.\. auto(?:class|function|data):: tsfuzzy\.(\w+)", text,
                                re.M))
    assert set(tsfuzzy.__all__) <= documented, set(tsfuzzy.__all__) - documented


@pytest.mark.slow
def test_sphinx_builds_with_warnings_as_errors(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    out = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                          "html", str(DOCS), str(tmp_path / "html")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-4000:]
    html = (tmp_path / "html" / "examples.html").read_text()
    for fig in ("pendulum_response.png", "relaxations.png", "fig03_track.png",
                "fig10_membership.png"):
        assert fig in html
        assert (tmp_path / "html" / "_images" / fig).stat().st_size > 10_000
    guide = (tmp_path / "html" / "guide" / "criteria.html").read_text()
    assert "cdn.jsdelivr" not in guide and "mathjax" in guide     # math renders offline
    assert any((tmp_path / "html" / "_static").rglob("tex-chtml*.js"))
    for name in ("cartpole_hinf.png", "output_feedback.png"):
        assert name in html
    index = (tmp_path / "html" / "index.html").read_text()
    assert "python -m pip install -e . &amp;&amp; python -m auv_example" in index
    assert "pendulum_response.png" in index and "certified_region" in index
    # the sidebar stays beside the content down to 940 px (alabaster's narrow layout)
    css = (tmp_path / "html" / "_static" / "alabaster.css").read_text()
    assert "@media screen and (max-width: 940px)" in css
    assert "max-width: 1280px" in (tmp_path / "html" / "_static" / "custom.css").read_text()
    ref = (tmp_path / "html" / "reference.html").read_text()
    for name in ("TSSystem", "pdc", "certified_region", "GuaranteedCost", "simulate"):
        assert f'id="tsfuzzy.{name}"' in ref
