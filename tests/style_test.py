"""Project hygiene: lint, public API docs, exports."""

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import tsfuzzy

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean():
    """ruff (a test dependency) through this interpreter: a missing ruff fails, not skips."""
    out = subprocess.run([sys.executable, "-m", "ruff", "check", str(ROOT)], capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("name", tsfuzzy.__all__)
def test_public_name_documented(name):
    obj = getattr(tsfuzzy, name)
    doc = inspect.getdoc(obj)
    assert doc and len(doc.splitlines()[0]) > 10, f"{name} needs a numpydoc summary line"
    if inspect.isfunction(obj) and obj.__module__.startswith("tsfuzzy"):
        sig = inspect.signature(obj)
        params = [p for p in sig.parameters if p not in ("self", "kwargs", "args")]
        if params and "Parameters" not in doc and "short for" not in doc:
            pytest.fail(f"{name} documents no Parameters section")
        assert sig.return_annotation is not inspect.Signature.empty, \
            f"{name} has no return type hint"


def test_every_module_export_is_reexported():
    import pkgutil
    for mod in pkgutil.iter_modules(tsfuzzy.__path__):
        module = __import__(f"tsfuzzy.{mod.name}", fromlist=["__all__"])
        for name in getattr(module, "__all__", []):
            assert name in tsfuzzy.__all__, f"tsfuzzy.{mod.name}.{name} not re-exported"


@pytest.mark.parametrize("name", [n for n in tsfuzzy.__all__
                                  if inspect.isclass(getattr(tsfuzzy, n))
                                  or inspect.isfunction(getattr(tsfuzzy, n))])
def test_public_name_has_examples(name):
    doc = inspect.getdoc(getattr(tsfuzzy, name)) or ""
    assert "Examples\n--------" in doc, f"{name} has no Examples section"


def test_no_private_name_is_imported_across_modules():
    """Modules of tsfuzzy and auv_example import no underscored name of another module."""
    import re
    pattern = re.compile(r"^\s*from \.+[\w.]* import \(?([^)]*?)\)?$", re.M)
    for pkg in ("tsfuzzy", "auv_example"):
        for path in (ROOT / pkg).glob("*.py"):
            for names in pattern.findall(path.read_text()):
                private = [n.strip() for n in names.replace("\n", ",").split(",")
                           if n.strip().startswith("_") and not n.strip().startswith("__")]
                assert not private, f"{path.name} imports private names {private}"
