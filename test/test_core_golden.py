"""The refactor guard of issue 18: every scenario case plans as it did at 9df9e9f.

test/data/golden/scenarios.json.xz was recorded by ``bench/golden.py record`` from a pristine
checkout of 9df9e9f: every query of every scenario file in paper and default mode, the route
scenario's routes and the reproduction grid.  Each case here is replanned and compared with its
recording (path to 1e-9 m, explored and generated counts exactly, cost to 1e-9 relative, and the
rest bench/golden.py lists).  The heavier bench worlds (test/data/golden/bench.json.xz) are
compared by ``make golden``.
"""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "test" / "data" / "golden" / "scenarios.json.xz"
sys.path.insert(0, str(ROOT / "bench"))

import golden  # noqa: E402  (bench/golden.py: the cases and the comparison)

RECORDED = golden.load(GOLDEN)
CASES = golden.all_cases((RECORDED["group"],))


def test_the_recording_covers_every_scenario_and_mode():
    names = set(RECORDED["cases"])
    scenarios = sorted(p.stem for p in (ROOT / "config" / "scenarios").glob("*.yaml"))
    assert len(names) >= 80
    for name in scenarios:
        assert {f"scenario/{name}/main/paper", f"scenario/{name}/main/default"} <= names, name
    assert any(n.startswith("route/") for n in names) and any(n.startswith("reproduce/") for n in names)


def test_the_recording_was_made_at_9df9e9f_with_the_clock_out_of_it():
    assert RECORDED["commit"].startswith("9df9e9f") and "uncommitted" not in RECORDED["commit"]
    assert RECORDED["pinned"]["anytime"] is False and RECORDED["pinned"]["max_planning_time"] >= 600
    for case in RECORDED["cases"].values():
        assert case["settings"]["max_planning_time"] == RECORDED["pinned"]["max_planning_time"]
        assert case["settings"]["anytime"] is False


@pytest.mark.parametrize("name", sorted(RECORDED["cases"]))
def test_plans_as_recorded(name):
    assert name in CASES, f"{name} is recorded but no longer a case (a scenario, query or route gone?)"
    diffs, _ = golden.compare_case(golden.run_case(CASES[name]), RECORDED["cases"][name])
    assert not diffs, f"{name} differs from its recording at 9df9e9f:\n  " + "\n  ".join(diffs)
