"""Bomb campaign (issue 15): huge inputs under a 2 GB address-space limit.

Each case runs in its own process under ``RLIMIT_AS`` (``ulimit -v``, default
2 000 000 KiB): gzip bombs and huge (sparse) files as replays, genome files,
checkpoints, trainer TOML configs and match-config JSON, through the Python
readers and the ``sos-evolve`` commands that read them; and batches far too
large for memory (``vector_env`` / ``agent_vector_env`` with huge ``num_envs``,
a trainer population of 100 000 networks of 64 hidden neurons).

A case passes when its process exits by itself (no signal: no SIGABRT from a
failed allocation, no SIGKILL, no SIGSEGV) with a clear error: a CLI prints one
``error:`` line and exits 1; a Python call raises ValueError, OSError or
MemoryError with a message. A panic, an abort, a traceback of another kind, or
success on input that cannot be right fails it. Each case's wall time is printed,
and the largest peak RSS of all cases.

    python tests/campaigns/bombs.py                # the full sizes (4 GiB bombs)
    python tests/campaigns/bombs.py --size-mib 16 --quick  # small bombs, CI

Exits 1 if a case failed; ``--json FILE`` writes the table.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import textwrap
import time
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BINARY = ROOT / "target" / "release" / "sos-evolve"
CHUNK = 16 << 20


def gzip_bomb(path: Path, size: int, head: bytes = b"", fill: bytes = b"\0") -> None:
    """One gzip member: `head`, then `fill` repeated to `size` bytes in all."""
    z = zlib.compressobj(9, zlib.DEFLATED, 31)
    block = fill * (CHUNK // len(fill))
    with path.open("wb") as f:
        f.write(z.compress(head))
        left = size - len(head)
        while left > 0:
            f.write(z.compress(block[: min(left, len(block))]))
            left -= len(block)
        f.write(z.flush())


def sparse(path: Path, size: int, head: bytes = b"") -> None:
    """`head`, then zero bytes (a hole: no disk used) up to `size`."""
    with path.open("wb") as f:
        f.write(head)
        f.truncate(size)


def replay_head(tmp: Path, players_per_team: int = 30, cycles: int = 100_000) -> bytes:
    """The start of the largest replay any config allows, up to its actions."""
    from sos_soccer_env.media.replay import record_game

    small = tmp / "small.replay.json"
    record_game(small, max_cycles=5)
    head = json.loads(small.read_text())
    head["config"].update(players_per_team=players_per_team, max_cycles=cycles)
    head["cycles"] = cycles
    head = {k: head[k] for k in ("format", "version", "meta", "config", "seed", "cycles")}
    return json.dumps(head)[:-1].encode() + b', "actions": ['


def checkpoint_head(run: Path) -> bytes:
    """A real checkpoint's text up to its population (config and next_generation first)."""
    text = (run / "checkpoint.json").read_text()
    start = text.index('"population":[', text.index('"next_generation"'))
    return text[: start + len('"population":[')].encode()


PY_CALL = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {root!r})
    try:
        {call}
    except (ValueError, OSError, MemoryError) as e:
        print(f"REJECTED {{type(e).__name__}}: {{e}}"[:400])
        sys.exit(0 if str(e) else 4)
    print("ACCEPTED")
    sys.exit(3)
    """
)


def limit(kib: int):
    def set_limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (kib * 1024, kib * 1024))

    return set_limit


def run_case(argv: list[str], kib: int, timeout: float) -> dict:
    t = time.monotonic()
    p = subprocess.Popen(
        argv,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=limit(kib),
    )
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        return {"ok": False, "why": f"timed out after {timeout} s", "out": out, "err": err}
    return {"code": p.returncode, "out": out, "err": err, "wall_s": time.monotonic() - t}


def judge(kind: str, r: dict) -> tuple[bool, str]:
    code, out, err = r.get("code"), r["out"].strip(), r["err"].strip()
    if code is None:
        return False, r["why"]
    if code < 0:
        return False, f"killed by signal {-code}: {err[-300:]}"
    if "panicked" in err or "memory allocation of" in err:
        return False, f"a panic or an allocation failure: {err[-300:]}"
    if kind == "cli":
        # One `error:` line; a TOML parse error adds the crate's few lines
        # pointing at the place.
        if code == 1 and err.startswith("error: ") and len(err) < 2000:
            return True, err.splitlines()[0]
        return False, f"exit {code}: {err[-300:]}"
    if code == 0 and out.startswith("REJECTED"):
        return True, out
    return False, f"exit {code}: {out[-200:]} {err[-300:]}"


def cases(tmp: Path, size: int, binary: Path, quick: bool) -> list[tuple[str, str, list[str]]]:
    """(name, 'cli' or 'py', argv) after making the files. `quick` keeps every
    command-line case (each a few milliseconds) and one Python call per kind."""
    py = sys.executable
    bin_ = str(binary)

    def call(code: str) -> list[str]:
        return [py, "-c", PY_CALL.format(root=str(ROOT), call=code)]

    # A small real run: its checkpoint head and a genome of the right kind.
    run = tmp / "run"
    subprocess.run(
        [
            bin_,
            "train",
            "--population",
            "4",
            "--generations",
            "2",
            "--hidden",
            "1",
            "-q",
            "--out",
            str(run),
        ],
        check=True,
        capture_output=True,
    )
    genome = run / "champion.json"
    out = []
    r_zero, r_space, r_sparse = (
        tmp / "zeros.replay.json.gz",
        tmp / "spaces.replay.json.gz",
        tmp / "sparse.replay.json",
    )
    gzip_bomb(r_zero, size)
    head = replay_head(tmp)
    gzip_bomb(r_space, size, head, b" ")
    sparse(r_sparse, size, head)
    for name, f in (
        ("zeros", r_zero),
        ("spaces after the largest config", r_space),
        ("sparse", r_sparse),
    ):
        if not quick or name == "zeros":
            out.append(
                (
                    f"replay {name}: load()",
                    "py",
                    call(f"from sos_soccer_env.media.replay import load; load({str(f)!r})"),
                )
            )
        out.append((f"replay {name}: sos-evolve replay", "cli", [bin_, "replay", str(f)]))
    g_gz, g_sparse = tmp / "genome.json", tmp / "sparse-genome.json"
    gzip_bomb(g_gz, size, genome.read_bytes()[:-1] + b',"x":"', b"a")
    sparse(g_sparse, size, genome.read_bytes()[:-1])
    for name, f in (("gzip", g_gz), ("sparse", g_sparse)):
        if not quick or name == "sparse":
            out.append(
                (
                    f"genome {name}: EvolvedTeam.load",
                    "py",
                    call(
                        f"from sos_soccer_env.teams.policies import EvolvedTeam; "
                        f"EvolvedTeam.load({str(f)!r})"
                    ),
                )
            )
        out.append((f"genome {name}: sos-evolve play", "cli", [bin_, "play", str(f), str(genome)]))
    for name, make in (
        ("gzip", lambda p: gzip_bomb(p, size, checkpoint_head(run), b" ")),
        ("sparse", lambda p: sparse(p, size)),
        ("sparse after a real head", lambda p: sparse(p, size, checkpoint_head(run))),
    ):
        d = tmp / f"cp-{len(out)}"
        subprocess.run(["cp", "-r", str(run), str(d)], check=True)
        (d / "checkpoint.prev.json").unlink(missing_ok=True)
        make(d / "checkpoint.json")
        out.append(
            (f"checkpoint {name}: train --resume", "cli", [bin_, "train", "--resume", str(d), "-q"])
        )
    t_gz, t_sparse = tmp / "gz.toml", tmp / "sparse.toml"
    gzip_bomb(t_gz, size, b"population = 4\n", b"#")
    sparse(t_sparse, size, b"population = 4\n# ")
    m_sparse = tmp / "sparse-match.json"
    sparse(m_sparse, size, b'{"max_cycles": 10, "x": "')
    for name, f in (("gzip", t_gz), ("sparse", t_sparse)):
        out.append(
            (
                f"trainer TOML {name}: train --config",
                "cli",
                [bin_, "train", "--config", str(f), "--out", str(tmp / "t"), "-q"],
            )
        )
    out.append(
        (
            "match config JSON sparse: play --match-config",
            "cli",
            [bin_, "play", str(genome), str(genome), "--match-config", str(m_sparse)],
        )
    )
    for n in (10**9,) if quick else (10**6, 10**7, 10**9):
        out.append(
            (
                f"vector_env(num_envs={n:.0e})",
                "py",
                call(f"import sos_soccer_env as s; s.vector_env(num_envs={n})"),
            )
        )
    for n in (10**8,) if quick else (10**6, 10**8):
        out.append(
            (
                f"agent_vector_env(num_matches={n:.0e})",
                "py",
                call(f"import sos_soccer_env as s; s.agent_vector_env(num_matches={n})"),
            )
        )
    out.append(
        (
            "train --population 100000 --hidden 64",
            "cli",
            [
                bin_,
                "train",
                "--population",
                "100000",
                "--hidden",
                "64",
                "--generations",
                "1",
                "--out",
                str(tmp / "big"),
                "-q",
            ],
        )
    )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size-mib", type=int, default=4096, help="each bomb's size (default 4096)")
    ap.add_argument("--limit-kib", type=int, default=2_000_000, help="RLIMIT_AS (ulimit -v)")
    ap.add_argument("--timeout", type=float, default=300, help="seconds per case")
    ap.add_argument(
        "--binary",
        type=Path,
        default=Path(os.environ.get("SOS_EVOLVE_BIN", DEFAULT_BINARY)),
        help="the sos-evolve binary (default: target/release/sos-evolve)",
    )
    ap.add_argument("--only", help="run only the cases whose name holds this")
    ap.add_argument("--quick", action="store_true", help="fewer Python cases (for CI)")
    ap.add_argument("--json", type=Path, help="write the table here")
    a = ap.parse_args(argv)
    if not hasattr(resource, "RLIMIT_AS"):
        print("SKIP: this platform has no RLIMIT_AS")
        return 0
    if not a.binary.exists():
        ap.error(f"no sos-evolve binary at {a.binary}: cargo build --release -p sos-evolve")
    rows, failed = [], 0
    with tempfile.TemporaryDirectory(prefix="sos-bombs-") as tmp:
        t = time.monotonic()
        all_cases = cases(Path(tmp), a.size_mib << 20, a.binary, a.quick)
        made_s = time.monotonic() - t
        for name, kind, args in all_cases:
            if a.only and a.only not in name:
                continue
            r = run_case(args, a.limit_kib, a.timeout)
            ok, what = judge(kind, r)
            failed += not ok
            rows.append(
                {"case": name, "ok": ok, "wall_s": round(r.get("wall_s", 0), 2), "what": what}
            )
            print(
                f"{'ok  ' if ok else 'FAIL'} {name} ({r.get('wall_s', 0):.2f} s): {what}",
                flush=True,
            )
    print(
        f"bombs: {len(rows)} cases, {len(rows) - failed} clear errors, {failed} failed "
        f"(bombs of {a.size_mib} MiB made in {made_s:.1f} s; RLIMIT_AS {a.limit_kib} KiB; "
        f"peak RSS of any case {resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss} KiB)"
    )
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
