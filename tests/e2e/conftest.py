"""End-to-end tests of `fcswarm run` / `fcswarm batch` against the real SITL binaries.

The binaries are looked up in $FCSWARM_BIN_DIR or build/host/sitl (`make e2e-tests`
builds them first). Scenarios are short variants of sitl/scenarios/cubic.toml, written
into each test's tmp directory with only `[run] duration_s` changed. Helpers: e2e_support.
"""

import os

import pytest

from e2e_support import BIN_DIR, BINARIES


@pytest.fixture(scope="session")
def binaries():
    missing = [b for b in BINARIES if not os.access(BIN_DIR / b, os.X_OK)]
    if missing:
        pytest.fail(f"SITL binaries missing in {BIN_DIR}: {', '.join(missing)} "
                    "(`make e2e-tests` builds them)")
    return BIN_DIR
