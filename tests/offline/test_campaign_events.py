"""scripts/campaign_events.py: the options reach the sim's command line (the sim itself is
replaced by a stub that records the command and writes a minimal dump)."""

import importlib.util
import json
import os

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
spec = importlib.util.spec_from_file_location(
    "campaign_events", os.path.join(REPO, "scripts", "campaign_events.py"))
ce = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ce)


@pytest.fixture
def stub_sim(monkeypatch, tmp_path):
    calls = []
    sim = tmp_path / "armchair-sim"
    sim.write_text("#!/bin/sh\nexit 0\n")
    sim.chmod(0o755)

    def fake_run(cmd, **kw):
        calls.append(cmd)
        dump = cmd[cmd.index("--dump") + 1]
        with open(dump, "w") as f:  # one plan, one capture by robot 0, the end
            f.write("plan 0 0 5 6 0.0\n")
            f.write("event 3000000 3 0 0 -1 2 0\n")
            f.write("team 6 1 0 0 0 0 2\n")
    monkeypatch.setattr(ce, "SIM", str(sim))
    monkeypatch.setattr(ce.subprocess, "run", fake_run)
    return calls


@pytest.mark.parametrize("rule", ["allocated", "any-pass"])
def test_capture_rule_reaches_the_sim(stub_sim, capsys, rule):
    assert ce.main(["--scenario", "env2_grouped", "--method", "open-loop", "--seeds", "1-2",
                    "--capture-rule", rule, "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["capture_rule"] == rule
    assert rep["missions"] == 2 and len(stub_sim) == 2
    for cmd in stub_sim:
        if rule == "allocated":  # the sim's default: not passed
            assert "--capture-rule" not in cmd
        else:
            assert cmd[cmd.index("--capture-rule") + 1] == "any-pass"
    assert rep["robot_captures"] == {"step 3 robot 1 target 2": 2}


def test_bad_capture_rule_is_refused(stub_sim):
    with pytest.raises(SystemExit) as e:
        ce.main(["--scenario", "env2_grouped", "--method", "open-loop",
                 "--capture-rule", "sometimes"])
    assert e.value.code == 2 and not stub_sim
