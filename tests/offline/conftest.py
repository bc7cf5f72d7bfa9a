"""Shared pytest set-up for tests/offline: import path and repository paths."""

import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OFFLINE = os.path.join(REPO, "offline")
if OFFLINE not in sys.path:
    sys.path.insert(0, OFFLINE)

SCENARIO_DIR = os.path.join(REPO, "scenarios")
FIXTURE_SCENARIOS = os.path.join(REPO, "tests", "data", "scenarios")
FIXTURE_TABLES = os.path.join(REPO, "tests", "data", "tables")


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def env1():
    from armchair_offline import scenario
    return scenario.load(os.path.join(SCENARIO_DIR, "env1_sparse.scn"))


@pytest.fixture(scope="session")
def env2():
    from armchair_offline import scenario
    return scenario.load(os.path.join(SCENARIO_DIR, "env2_grouped.scn"))


def run_module(module, *args):
    """Run `python -m module args` with the offline package importable; returns the
    CompletedProcess (text)."""
    import subprocess
    env = dict(os.environ)
    env["PYTHONPATH"] = OFFLINE + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return subprocess.run([sys.executable, "-m", module, *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=120)
