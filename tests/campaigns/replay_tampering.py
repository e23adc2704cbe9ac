"""Replay-tampering campaign (issue 15): every field of a real replay, mutated.

A replay made by the package (``record_game``, gzip) is taken apart into its JSON;
every path in it (each leaf and each object or array: config options, seed,
cycles, meta, actions, every frame value, the scales and hashes, events, result,
format, version) is mutated in several ways: another number, zero, negative, huge,
a fraction for an integer, another type, removed, an unknown key, a duplicated or
emptied array. Each mutated file must be

- **rejected** by both readers that verify: Python's ``Replay.from_bytes`` (what
  ``load()`` does) raises ``ValueError``, and ``sos-evolve replay FILE`` exits 1
  with one ``error:`` line and no panic; or
- **accepted by both, without effect**: the loaded replay serializes to the same
  JSON as the untouched one (``to_json``: config, seed, actions, frames, events,
  result, meta), re-simulates to the same report, and the viewer page (Python's
  ``html()`` and the CLI's ``--html`` file) is byte for byte the same.

Anything else (one reader accepting what the other refuses, an accepted change
that shows, another exception, a panic) is a hole and is listed.

    python tests/campaigns/replay_tampering.py              # every case
    python tests/campaigns/replay_tampering.py --cases 200  # a seeded sample

Prints a summary and exits 1 if a hole was found; ``--json FILE`` writes the
counts. ``tests/test_campaigns.py`` runs a small sample in CI.
"""

from __future__ import annotations

import argparse
import copy
import gzip
import json
import os
import random
import subprocess
import sys
import tempfile
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sos_soccer_env.media.replay import Replay, record_game

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BINARY = ROOT / "target" / "release" / "sos-evolve"
MISSING = object()  # the value of a removed field

Path_ = tuple[Any, ...]  # keys and indices from the document's root


def make_replay(path: Path) -> bytes:
    """A real game: noise on (so the seed matters), 3 a side, 80 cycles."""
    record_game(path, "chase", "passing", seed=5, noise=True, players_per_team=3, max_cycles=80)
    return path.read_bytes()


def paths(doc: Any, prefix: Path_ = ()) -> Iterator[Path_]:
    """Every path in the document, containers before their contents (root excluded)."""
    if isinstance(doc, dict):
        items = doc.items()
    elif isinstance(doc, list):
        items = enumerate(doc)
    else:
        return
    for k, v in items:
        yield (*prefix, k)
        yield from paths(v, (*prefix, k))


def get(doc: Any, path: Path_) -> Any:
    for k in path:
        doc = doc[k]
    return doc


def mutations(value: Any) -> list[tuple[str, Any]]:
    """(name, new value) for one field; MISSING removes it."""
    out: list[tuple[str, Any]] = [("removed", MISSING), ("null", None)]
    if isinstance(value, bool):
        out += [("flipped", not value), ("number", int(value)), ("string", str(value))]
    elif isinstance(value, int):
        out += [
            ("changed", value + 1),
            ("zero", 0),
            ("negative", -value if value else -1),
            ("huge", 2**64),
            ("huge float", 1e300),
            ("fraction", value + 0.5),
            ("string", str(value)),
            ("array", [value]),
        ]
    elif isinstance(value, float):
        out += [
            ("changed", value * 1.5 + 0.125),
            ("zero", 0.0),
            ("negative", -value if value else -1.0),
            ("huge", 1e300),
            ("tiny", 1e-300),
            ("string", str(value)),
            ("array", [value]),
        ]
    elif isinstance(value, str):
        out += [
            ("changed", value[:-1] + ("A" if value[-1:] != "A" else "B")),
            ("empty", ""),
            ("longer", value + value[:4]),
            ("number", 7),
            ("array", [value]),
        ]
    elif isinstance(value, list):
        out += [("empty", []), ("number", 0), ("object", {})]
        if value:
            out += [("last duplicated", [*value, value[-1]]), ("first dropped", value[1:])]
    elif isinstance(value, dict):
        out += [("empty", {}), ("number", 0), ("array", []), ("unknown key", {**value, "x": 1})]
    return out


def cases(doc: dict) -> list[tuple[Path_, str, Any]]:
    """Every (path, mutation name, new value) that changes the document."""
    out = []
    for path in paths(doc):
        old = get(doc, path)
        for name, new in mutations(old):
            if new is MISSING or json.dumps(new) != json.dumps(old):
                out.append((path, name, new))
    return out


def mutated(doc: dict, path: Path_, new: Any) -> dict:
    doc = copy.deepcopy(doc)
    parent = get(doc, path[:-1])
    if new is MISSING:
        del parent[path[-1]]
    else:
        parent[path[-1]] = new
    return doc


def python_reads(data: bytes) -> tuple[str, Any]:
    """('ok', (json, report, html)) or ('rejected', message) or ('other', repr)."""
    try:
        r = Replay.from_bytes(data)
    except ValueError as e:
        return "rejected", str(e)
    except BaseException as e:  # noqa: BLE001 - anything else is what is looked for
        return "other", f"{type(e).__name__}: {e}"
    return "ok", (r.to_json(), r.verify(), r.html())


def cli_reads(binary: Path, file: Path, html: Path) -> tuple[str, str]:
    """('ok', html bytes as text) or ('rejected', the error line) or ('other', what)."""
    html.unlink(missing_ok=True)
    p = subprocess.run(
        [str(binary), "replay", str(file), "--html", str(html)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    err = p.stderr.strip()
    if p.returncode == 0:
        return "ok", html.read_text()
    one_line = err.startswith("error: ") and "\n" not in err and "panick" not in err
    # 1: the command failed (usage errors are 2; neither is a crash's code).
    if p.returncode == 1 and one_line and not html.exists():
        return "rejected", err
    return "other", f"exit {p.returncode}: {err[-500:]}"


def label(path: Path_) -> str:
    return "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in path).lstrip(".")


def run(cases_wanted: int | None, binary: Path, seed: int, verbose: bool) -> dict:
    with tempfile.TemporaryDirectory(prefix="sos-tamper-") as tmp:
        tmp = Path(tmp)
        original = make_replay(tmp / "game.replay.json.gz")
        doc = json.loads(gzip.decompress(original))
        base_kind, base = python_reads(original)
        assert base_kind == "ok", base
        cli_kind, cli_html = cli_reads(binary, tmp / "game.replay.json.gz", tmp / "base.html")
        assert cli_kind == "ok", cli_html
        everything = cases(doc)
        chosen = everything
        if cases_wanted is not None and cases_wanted < len(everything):
            chosen = random.Random(seed).sample(everything, cases_wanted)
        file, html = tmp / "case.replay.json.gz", tmp / "case.html"
        tally: Counter = Counter()
        by_group: Counter = Counter()
        holes: list[str] = []
        for path, name, new in chosen:
            data = gzip.compress(json.dumps(mutated(doc, path, new)).encode(), mtime=0)
            file.write_bytes(data)
            py_kind, py = python_reads(data)
            cl_kind, cl = cli_reads(binary, file, html)
            where = f"{label(path)} {name}"
            if py_kind == cl_kind == "rejected":
                tally["rejected"] += 1
            elif py_kind == cl_kind == "ok":
                same = py == base and cl == cli_html
                tally["accepted without effect" if same else "accepted WITH effect"] += 1
                if not same:
                    holes.append(f"{where}: accepted, and it shows")
            else:
                tally["hole"] += 1
                holes.append(f"{where}: python {py_kind} ({str(py)[:200]}), cli {cl_kind} ({cl})")
            by_group[(label(path[:1]), "rejected" if py_kind == "rejected" else py_kind)] += 1
            if verbose:
                print(f"{where}: python {py_kind}, cli {cl_kind}", flush=True)
    return {
        "paths": sum(1 for _ in paths(doc)),
        "all_cases": len(everything),
        "cases": len(chosen),
        "tally": dict(tally),
        "by_top_level_field": {f"{g} {k}": n for (g, k), n in sorted(by_group.items())},
        "holes": holes,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=None, help="a seeded sample (default: all)")
    ap.add_argument("--seed", type=int, default=0, help="the sample's seed")
    ap.add_argument(
        "--binary",
        type=Path,
        default=Path(os.environ.get("SOS_EVOLVE_BIN", DEFAULT_BINARY)),
        help="the sos-evolve binary (default: target/release/sos-evolve)",
    )
    ap.add_argument("--json", type=Path, help="write the counts here")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    if a.cases is not None and a.cases < 1:
        ap.error("--cases must be >= 1")
    if not a.binary.exists():
        ap.error(f"no sos-evolve binary at {a.binary}: cargo build --release -p sos-evolve")
    report = run(a.cases, a.binary, a.seed, a.verbose)
    if a.json:
        a.json.write_text(json.dumps(report, indent=1))
    print(
        f"replay tampering: {report['cases']} of {report['all_cases']} cases "
        f"({report['paths']} paths): {report['tally']}"
    )
    for line in report["by_top_level_field"].items():
        print(f"  {line[0]}: {line[1]}")
    for hole in report["holes"]:
        print(f"HOLE {hole}")
    return 1 if report["holes"] else 0


if __name__ == "__main__":
    sys.exit(main())
