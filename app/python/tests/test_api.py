"""Every public name of the package has a docstring (help() shows it), and the package is typed
(py.typed, a stub of its native half that names what the native module has)."""

import ast
import inspect
from pathlib import Path

import dynasim
import dynasim._dynasim as native
import dynasim.gym as gym


def public(mod):
    names = getattr(mod, "__all__", None) or [n for n in dir(mod) if not n.startswith("_")]
    for name in names:
        obj = getattr(mod, name)
        if inspect.isclass(obj) or callable(obj):
            yield f"{mod.__name__}.{name}", obj
            if inspect.isclass(obj):
                for k, v in vars(obj).items():
                    if not k.startswith("_") and (callable(v) or isinstance(v, property)):
                        yield f"{mod.__name__}.{name}.{k}", v


def test_every_public_name_has_a_docstring():
    missing = [n for mod in (dynasim, gym, native) for n, obj in public(mod) if not inspect.getdoc(obj)]
    assert not missing, missing


def test_the_package_is_typed_and_its_stub_names_the_native_module():
    pkg = Path(dynasim.__file__).parent
    assert (pkg / "py.typed").exists()
    stub = ast.parse((pkg / "_dynasim.pyi").read_text())
    stubbed = {n.name for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    stubbed |= {t.target.id for t in stub.body if isinstance(t, ast.AnnAssign)}
    have = {n for n in dir(native) if not n.startswith("_")} | {"__version__"}
    have.discard("__version__")
    assert have <= stubbed | {"__version__"}, sorted(have - stubbed)
