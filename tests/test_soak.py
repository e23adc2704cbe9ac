"""The soak run in its CI form (issue 8, item 4): `scripts/soak.py` trains a
population of 50 for SOS_SOAK_SECONDS (default 30) and checks that the
trainer's RSS stays flat after warm-up and that SIGINT stops it with a
checkpoint. The long run and its figures: RELIABILITY.md."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from trainer_binary import trainer_binary

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc (Linux only)")
def test_soak_memory_stays_flat(tmp_path):
    seconds = os.environ.get("SOS_SOAK_SECONDS", "30")
    report = tmp_path / "soak.json"
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "scripts" / "soak.py"),
            "--seconds",
            seconds,
            "--interval",
            "1",
            "--binary",
            str(trainer_binary()),
            "--out",
            str(tmp_path / "run"),
            "--json",
            str(report),
        ],
        capture_output=True,
        text=True,
        timeout=float(seconds) + 300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    r = json.loads(report.read_text())
    assert r["ok"] and r["exit_code"] == 130 and r["checkpoint"], r["problems"]
    assert r["generations"] >= 1
    print(
        f"soak {r['wall_s']} s: {r['generations']} generations, RSS after warm-up "
        f"{r['rss_kib']['after_warmup']} KiB, end {r['rss_kib']['end']} KiB, "
        f"slope {r['slope_kib_per_min']} KiB/min"
    )
