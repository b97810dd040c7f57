"""Sphinx configuration of the tsfuzzy documentation.

Build with ``python -m sphinx -W -b html docs OUT``.  The example scripts of
``docs/examples`` are run at the start of every build; their figures go to
``docs/examples/_figures`` and are shown on the example pages.
"""

import os
import runpy
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

project = "tsfuzzy"
author = "tsfuzzy developers"
copyright = "2026, tsfuzzy developers"
release = "0.1.0"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",     # a local MathJax copy: the math renders offline
    "numpydoc",
]
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
autodoc_default_options = {"members": False}
autosummary_generate = False
exclude_patterns = ["_build", "examples/_figures/*.json"]
html_theme = "alabaster"
# page_width is alabaster's breakpoint of the narrow layout (the sidebar below the page):
# 940 px, so that the sidebar stays beside the content on laptop screens; above it
# _static/custom.css lets the page grow to 1280 px (88-column code beside the sidebar)
html_theme_options = {"page_width": "940px", "body_max_width": "none", "sidebar_width": "230px"}
html_static_path = ["_static"]
suppress_warnings = ["config.cache"]
doctest_global_setup = "import numpy as np, sympy as sp, tsfuzzy"

FIGURES = HERE / "examples" / "_figures"


def run_examples(app):
    """Run every example script once per build, writing its figures and its printed
    output (``_figures/<script>.txt``, shown under the script on the examples page)."""
    import contextlib
    import io
    import warnings

    FIGURES.mkdir(parents=True, exist_ok=True)
    os.environ["TSFUZZY_EXAMPLES_OUT"] = str(FIGURES)
    argv = sys.argv
    for script in sorted((HERE / "examples").glob("*.py")):
        sys.argv = [str(script), str(FIGURES)]
        printed = io.StringIO()
        try:
            with contextlib.redirect_stdout(printed), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                runpy.run_path(str(script), run_name="__main__")
        finally:
            sys.argv = argv
        (FIGURES / f"{script.stem}.txt").write_text(printed.getvalue())


def setup(app):
    app.connect("builder-inited", run_examples)
