#!/usr/bin/env python3
"""Soak run: a long `sos-evolve train` whose memory must stay flat.

Starts the trainer (population 50 by default, a checkpoint every 10
generations), samples its resident memory (VmRSS in /proc/PID/status) every
few seconds, stops it with SIGINT (Ctrl-C: it must exit 130 with a
checkpoint), and reports RSS at start, middle and end and the slope of a
least-squares line through the samples after warm-up. Exits 1 when the RSS
grows more than the allowed amount over the measured span, or the trainer
fails. Linux only (reads /proc). Standard library only.

    scripts/soak.py --seconds 1500            # the long run (25 min)
    scripts/soak.py --seconds 30 --json r.json   # the CI form (tests/test_soak.py)
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def rss_kib(pid: int) -> int | None:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        return None
    return None


def lines(path: Path) -> int:
    try:
        with open(path, "rb") as f:
            return sum(1 for _ in f)
    except FileNotFoundError:
        return 0


def slope_per_min(samples: list[tuple[float, int]]) -> float:
    """Least-squares slope of RSS (KiB) over time, in KiB per minute."""
    n = len(samples)
    if n < 2:
        return 0.0
    mt = sum(t for t, _ in samples) / n
    mr = sum(r for _, r in samples) / n
    var = sum((t - mt) ** 2 for t, _ in samples)
    if var == 0:
        return 0.0
    return sum((t - mt) * (r - mr) for t, r in samples) / var * 60.0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--seconds", type=float, default=1500.0, help="how long to train (default 1500)")
    p.add_argument("--population", type=int, default=50)
    p.add_argument("--threads", type=int, default=0, help="trainer threads (0 = one per core)")
    p.add_argument("--interval", type=float, default=3.0, help="seconds between RSS samples")
    p.add_argument(
        "--warmup", type=float, default=0.2, help="fraction of the run before the measured span"
    )
    p.add_argument(
        "--max-growth-mib",
        type=float,
        default=4.0,
        help="allowed RSS growth over the measured span, by the fitted line (default 4 MiB)",
    )
    p.add_argument(
        "--binary",
        default=os.environ.get("SOS_EVOLVE_BIN", str(ROOT / "target/release/sos-evolve")),
    )
    p.add_argument("--out", help="run directory (default: a new one under /tmp)")
    p.add_argument("--json", help="also write the report here")
    a = p.parse_args(argv)

    if not Path("/proc/self/status").exists():
        print("soak: needs Linux /proc", file=sys.stderr)
        return 2
    out = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="sos-soak-", dir="/tmp")) / "run"
    cmd = [
        a.binary,
        "train",
        "--population",
        str(a.population),
        "--generations",
        "100000000",
        "--threads",
        str(a.threads),
        "--checkpoint-interval",
        "10",
        "--out",
        str(out),
        "--force",
        "-q",
    ]
    print("soak:", " ".join(cmd), flush=True)
    stderr_path = out.parent / (out.name + ".stderr")
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(stderr_path, "wb") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        t0 = time.monotonic()
        samples: list[tuple[float, int]] = []
        gens: list[tuple[float, int]] = []
        while True:
            now = time.monotonic() - t0
            if proc.poll() is not None:
                break
            r = rss_kib(proc.pid)
            if r is not None:
                samples.append((now, r))
                gens.append((now, lines(out / "log.jsonl")))
            if now >= a.seconds:
                break
            time.sleep(min(a.interval, max(0.05, a.seconds - now)))
        exited_early = proc.poll() is not None
        if not exited_early:
            proc.send_signal(signal.SIGINT)
        try:
            code = proc.wait(timeout=600)
        except subprocess.TimeoutExpired:
            proc.kill()
            code = proc.wait()
    wall = time.monotonic() - t0
    stderr = stderr_path.read_text(errors="replace")
    generations = lines(out / "log.jsonl")

    measured = [s for s in samples if s[0] >= a.warmup * samples[-1][0]] if samples else []
    slope = slope_per_min(measured)
    span_min = (measured[-1][0] - measured[0][0]) / 60.0 if len(measured) > 1 else 0.0
    growth_mib = slope * span_min / 1024.0

    def pick(f: float) -> int | None:
        if not samples:
            return None
        return samples[min(len(samples) - 1, int(f * (len(samples) - 1)))][1]

    report = {
        "command": cmd,
        "wall_s": round(wall, 1),
        "samples": len(samples),
        "interval_s": a.interval,
        "generations": generations,
        "generations_per_s": round(generations / wall, 2) if wall else None,
        "rss_kib": {
            "start": pick(0.0),
            "after_warmup": measured[0][1] if measured else None,
            "middle": pick(0.5),
            "end": pick(1.0),
            "min": min((r for _, r in samples), default=None),
            "max": max((r for _, r in samples), default=None),
        },
        "slope_kib_per_min": round(slope, 2),
        "growth_over_measured_span_mib": round(growth_mib, 3),
        "measured_span_min": round(span_min, 2),
        "exit_code": code,
        "checkpoint": (out / "checkpoint.json").exists(),
        "run_dir": str(out),
        "samples_s_kib": [[round(t, 1), r] for t, r in samples],
    }
    problems = []
    if exited_early:
        problems.append(f"the trainer exited on its own (code {code}): {stderr.strip()[-500:]}")
    elif code != 130:
        problems.append(f"SIGINT gave exit code {code}, expected 130: {stderr.strip()[-500:]}")
    if not report["checkpoint"]:
        problems.append("no checkpoint after SIGINT")
    if growth_mib > a.max_growth_mib:
        problems.append(
            f"RSS grew {growth_mib:.2f} MiB over the measured span (allowed {a.max_growth_mib})"
        )
    if len(measured) < 3:
        problems.append("too few samples")
    report["ok"] = not problems
    report["problems"] = problems
    if a.json:
        Path(a.json).write_text(json.dumps(report, indent=2) + "\n")
    del report["samples_s_kib"]
    print(json.dumps(report, indent=2))
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
