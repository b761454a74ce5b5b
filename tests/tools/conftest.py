"""Shared fixtures of the tools tests: a synthetic run log with known answers."""

import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
try:
    import fcswarm  # noqa: F401
except ImportError:  # not installed (pip install -e tools): use the source tree
    sys.path.insert(0, str(REPO / "tools"))
os.environ.setdefault("FCSWARM_LCMGEN", str(REPO / "build" / "host" / "lcmgen" / "python"))

from synthetic import SyntheticRun  # noqa: E402

SITL_BIN = Path(os.environ.get("FCSWARM_BIN_DIR", REPO / "build" / "host" / "sitl"))
SITL_BINARIES = ("fcswarm-batch",)


@pytest.fixture(scope="session")
def sitl_bins():
    """The SITL binaries the end-to-end tools tests run: missing ones fail the test (never a
    silent skip); `make tools-tests` builds them first."""
    missing = [b for b in SITL_BINARIES if not os.access(SITL_BIN / b, os.X_OK)]
    if missing:
        pytest.fail(f"SITL binaries missing in {SITL_BIN}: {', '.join(missing)} "
                    "(`make tools-tests` builds them)")
    return SITL_BIN


@pytest.fixture(scope="session")
def run(tmp_path_factory):
    """A 4 s, 12-UAV synthetic run (SyntheticRun) written as an LCM log."""
    r = SyntheticRun()
    r.write(tmp_path_factory.mktemp("log") / "run.lcmlog")
    return r
