"""The issue-15 campaigns in their CI size (``tests/campaigns/``; the full runs and
their figures: RELIABILITY.md).

- Replay tampering: a seeded sample of the (path, mutation) cases of a real
  replay; each must be refused by ``load()`` and ``sos-evolve replay`` alike, or
  be accepted by both without any effect.
- Bombs: gzip bombs and huge files for every file reader, and batches too large
  for memory, each in a process under ``RLIMIT_AS`` of 2 GB: a clear error,
  never an abort.
"""

import subprocess
import sys
from pathlib import Path

import pytest
from trainer_binary import trainer_binary

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGNS = ROOT / "tests" / "campaigns"


def campaign(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(CAMPAIGNS / script), "--binary", str(trainer_binary()), *args],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_replay_tampering_sample_is_refused_or_without_effect():
    p = campaign("replay_tampering.py", "--cases", "150", "--seed", "1")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "replay tampering: 150 of " in p.stdout and "HOLE" not in p.stdout, p.stdout


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_AS, sparse files and fork (Linux)")
def test_bombs_under_a_2_gb_limit_are_clear_errors():
    import resource

    if not hasattr(resource, "RLIMIT_AS"):
        pytest.skip("this platform has no RLIMIT_AS")
    p = campaign("bombs.py", "--size-mib", "16", "--quick")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert " 0 failed" in p.stdout, p.stdout
