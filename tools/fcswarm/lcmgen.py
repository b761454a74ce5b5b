"""Binds the lcm-gen Python code of package ``fcswarm`` into this package.

lcm-gen writes ``<dir>/fcswarm/<type>.py`` whose code refers to its sibling types
as ``fcswarm.<type>`` (the class, bound by the generated ``__init__``). This tools
package is also named ``fcswarm``, so the generated directory is appended to its
``__path__`` and each class bound as an attribute, as the generated ``__init__``
would do.

The directory is ``$FCSWARM_LCMGEN`` (the ``python`` directory given to
``lcm-gen --ppath``) if set, else ``<repo>/build/host/lcmgen/python``.
"""

import importlib
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DEFAULT_DIR = REPO / "build" / "host" / "lcmgen" / "python"

_classes = None


class TypesNotGenerated(ImportError):
    pass


def generated_dir():
    """The directory that holds the generated ``fcswarm/`` package."""
    env = os.environ.get("FCSWARM_LCMGEN")
    return Path(env) if env else DEFAULT_DIR


def load():
    """Imports every generated type once; returns {name: class}."""
    global _classes
    if _classes is not None:
        return _classes
    pkg_dir = generated_dir() / "fcswarm"
    names = sorted(p.stem for p in pkg_dir.glob("*_t.py"))
    if not names:
        raise TypesNotGenerated(
            f"generated LCM Python types not found in {pkg_dir}: run `make lcmtypes` "
            "(or set FCSWARM_LCMGEN to the directory given to lcm-gen --ppath)")
    pkg = sys.modules[__package__]
    if str(pkg_dir) not in pkg.__path__:
        pkg.__path__.append(str(pkg_dir))
    classes = {}
    for name in names:
        module = importlib.import_module(f"{__package__}.{name}")
        classes[name] = getattr(module, name)
    for name, cls in classes.items():
        setattr(pkg, name, cls)  # the generated code calls fcswarm.<name>._decode_one
    _classes = classes
    return classes


def by_fingerprint():
    """{8-byte packed fingerprint: class} of every generated type."""
    return {cls._get_packed_fingerprint(): cls for cls in load().values()}
