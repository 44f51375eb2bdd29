"""The validation benchmark CLI runs and reports what it promises (no wall-clock asserts)."""

import json
import subprocess
import sys


def test_validation_bench_json_last_line():
    out = subprocess.run([sys.executable, "-m", "pattern_generator.validation_bench", "--json",
                          "--repeat", "5"], capture_output=True, text=True, check=True,
                         timeout=300)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["ok"] and r["failures"] == []
    assert r["samples"] == 641 and r["motion_time_s"] == 3.2 and r["pairs"] == 23
    assert r["repeat"] == 5 and r["fcl_calls"] == 0
    for k in ("collision_time_s", "limits_time_s", "total_time_s", "time_ratio"):
        assert r[k] > 0
    assert r["total_time_s"] >= r["collision_time_s"]
    assert 0.03 < r["min_distance_m"] < 0.045
