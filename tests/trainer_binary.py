"""The `sos-evolve` binary the subprocess tests run.

$SOS_EVOLVE_BIN if set; else the newest of the release build and the dev build
that `cargo test` leaves in target/debug (the test command builds only that one:
sos-evolve and sos-soccer are opt-level 3 in the dev profile, and building a
release copy here cost the test command about two minutes); else a dev build,
which reuses `cargo test`'s artifacts.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BUILDS = [ROOT / "target" / "release" / "sos-evolve", ROOT / "target" / "debug" / "sos-evolve"]


def trainer_binary() -> Path:
    if "SOS_EVOLVE_BIN" in os.environ:
        return Path(os.environ["SOS_EVOLVE_BIN"])
    built = [b for b in BUILDS if b.exists()]
    if built:
        return max(built, key=lambda b: b.stat().st_mtime)
    if shutil.which("cargo") is None:
        pytest.skip("no sos-evolve build under target/ and no cargo to build one")
    subprocess.run(["cargo", "build", "-q", "-p", "sos-evolve"], cwd=ROOT, check=True)
    return BUILDS[1]
