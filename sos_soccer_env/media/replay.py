"""Replays: record a game to a file, check it, watch it.

A replay file (JSON, gzip-compressed when the name ends in ``.gz``) holds the
config, the seed, every cycle's exact actions, every cycle's positions,
headings, ball and score (quantized to 1 cm and 0.1 degree, plus a hash of the
exact state) and the events (kicks, goals, outs). ``verify`` plays the actions
again and checks that every cycle comes out bit for bit the same.

Record any game of the envs with a wrapper; the env itself is unchanged::

    env = RecordReplay(sos_soccer_env.parallel_env(), "game.replay.json.gz")
    ...  # play as usual: the file is written at the final whistle (and on close())

    replay = load("game.replay.json.gz")  # re-simulated: a ValueError if any cycle differs
    replay.verify()                    # again, returning the report
    replay.write_html("game.html")     # the self-contained web viewer
    replay.save_video("game.gif")      # or .mp4 (the 'video' extra)
    frame = replay.render(120)         # an RGB frame of cycle 120

Command line: ``python -m sos_soccer_env.media.replay --help``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from functools import cached_property
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

from sos_soccer_env import _core
from sos_soccer_env.media import video

#: The format tag and version of the files this build writes.
FORMAT: str = _core.REPLAY_FORMAT
VERSION: int = _core.REPLAY_VERSION


class Replay:
    """A loaded and checked replay (see the module docs)."""

    def __init__(self, core: Any, path: Path | None = None):
        self._core = core
        self.path = path

    @classmethod
    def load(cls, path: str | Path, verify: bool = True) -> Replay:
        """Reads a replay and re-simulates it: a damaged or foreign file, or one whose
        game does not reproduce bit for bit, is a ValueError saying what is wrong, a
        missing one an OSError. ``verify=False`` skips the re-simulation (only for files
        you made yourself: what such a replay shows may not be the game it claims)."""
        path = Path(path)
        return cls(_core.ReplayFile.load(path, verify=bool(verify)), path)

    @classmethod
    def from_bytes(cls, data: bytes, verify: bool = True) -> Replay:
        """A replay from file contents, re-simulated unless ``verify=False`` (see ``load``)."""
        return cls(_core.ReplayFile.from_bytes(data, verify=bool(verify)))

    # -- what it holds ----------------------------------------------------------

    @property
    def cycles(self) -> int:
        """Cycles played; frames are 0..=cycles."""
        return self._core.cycles

    @property
    def num_frames(self) -> int:
        return self._core.cycles + 1

    @property
    def seed(self) -> int:
        return self._core.seed

    @property
    def version(self) -> int:
        return self._core.version

    @cached_property
    def config(self) -> dict[str, Any]:
        return json.loads(self._core.config_json)

    @property
    def meta(self) -> dict[str, str]:
        return self._core.meta

    @cached_property
    def events(self) -> list[dict[str, Any]]:
        """Kicks, goals and outs: dicts with ``kind``, ``cycle`` and ``player`` or ``team``."""
        return json.loads(self._core.events_json)

    @cached_property
    def result(self) -> dict[str, Any]:
        """Final score, fitness, guideline counts and cycles (lists of home, away)."""
        return json.loads(self._core.result_json)

    @cached_property
    def _frames(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._core.frames()

    @property
    def players(self) -> np.ndarray:
        """float32 (frames, players, 3): x, y (metres) and heading (degrees), home first."""
        return self._frames[0]

    @property
    def ball(self) -> np.ndarray:
        """float32 (frames, 2): ball x, y."""
        return self._frames[1]

    @property
    def score(self) -> np.ndarray:
        """int64 (frames, 2): goals of home and away after each cycle."""
        return self._frames[2]

    @cached_property
    def actions(self) -> np.ndarray:
        """float32 (cycles, players, 4): the actions exactly as they were stepped."""
        return self._core.actions()

    # -- what it does -----------------------------------------------------------

    def verify(self) -> dict[str, Any]:
        """Re-simulates the game from (config, seed, actions); returns ``{cycles, score,
        events}`` or raises ValueError naming the first cycle that does not reproduce."""
        return json.loads(self._core.verify())

    def render(self, cycle: int, width: int = 640, height: int = 440) -> np.ndarray:
        """Frame ``cycle`` as an RGB uint8 array (height, width, 3)."""
        if not 0 <= int(cycle) <= self.cycles:
            raise ValueError(
                f"cycle {cycle} is out of range: the replay has frames 0..={self.cycles}"
            )
        return self._core.render(int(cycle), int(width), int(height))

    def iter_frames(
        self, width: int = 640, height: int = 440, every: int = 1
    ) -> Iterator[np.ndarray]:
        """Every ``every``-th frame (the last one always included), drawn."""
        if every < 1:
            raise ValueError(f"every must be >= 1, got {every}")
        cycles = list(range(0, self.cycles + 1, every))
        if cycles[-1] != self.cycles:
            cycles.append(self.cycles)
        for c in cycles:
            yield self._core.render(c, int(width), int(height))

    def html(self) -> str:
        """The self-contained web viewer page."""
        return self._core.html()

    def write_html(self, path: str | Path) -> Path:
        """Writes the web viewer page (one HTML file, no network needed) and returns its path."""
        path = Path(path)
        self._core.write_html(path)
        return path

    def save_video(
        self,
        path: str | Path,
        fps: float | None = None,
        width: int = 640,
        height: int = 440,
        every: int = 1,
    ) -> Path:
        """Writes the game as a GIF or MP4 (see ``media.video.save_video``); real time
        by default. Needs the ``video`` extra."""
        return video.save_video(self, path, fps=fps, width=width, height=height, every=every)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        self._core.save(path)
        return path

    def to_json(self) -> str:
        return self._core.to_json()

    def __repr__(self) -> str:
        s = self.result["score"]
        where = f" {str(self.path)!r}" if self.path else ""
        return f"<Replay{where}: {self.cycles} cycles, {s[0]} - {s[1]}, seed {self.seed}>"


def load(path: str | Path, verify: bool = True) -> Replay:
    """Reads a replay file and re-simulates it (see ``Replay.load``)."""
    return Replay.load(path, verify=verify)


def verify(path: str | Path) -> dict[str, Any]:
    """Reads a replay and re-simulates it once; returns the report (``Replay.verify``)."""
    return load(path, verify=False).verify()


def write_html(replay: Replay | str | Path, out: str | Path) -> Path:
    """Writes the web viewer page of a replay (or replay file) to ``out``."""
    if not isinstance(replay, Replay):
        replay = load(replay)
    return replay.write_html(out)


def save_video(replay: Replay | str | Path, out: str | Path, **options: Any) -> Path:
    """Writes a replay (or replay file) as a GIF or MP4 to ``out``; ``options`` as in
    ``Replay.save_video`` (fps, width, height, every)."""
    if not isinstance(replay, Replay):
        replay = load(replay)
    return replay.save_video(out, **options)


# -- recording ------------------------------------------------------------------


def _soccer_env(env: Any) -> Any:
    """The sos-soccer env inside wrappers: the object that owns the match batch."""
    seen = env
    for _ in range(32):
        if hasattr(seen, "_batch") and hasattr(seen, "_actions"):
            return seen
        inner = getattr(seen, "env", None)
        if inner is None:
            inner = getattr(seen, "unwrapped", None)
            if inner is seen:
                inner = None
        if inner is None:
            break
        seen = inner
    raise ValueError(
        f"{env!r} is not a sos-soccer env: RecordReplay wraps parallel_env() or SoccerTeamEnv"
    )


class _Recording:
    """Shared by both wrappers: a recorder per game, saved at the final whistle."""

    def __init__(self, env: Any, path: str | Path, meta: dict[str, str] | None):
        self._soccer = _soccer_env(env)
        self.path_template = str(path)
        self.meta = {str(k): str(v) for k, v in (meta or {}).items()}
        self.episode = -1
        self.saved: list[Path] = []
        self._recorder = None
        self._dirty = False

    def started(self) -> None:
        self._flush()
        self.episode += 1
        self._recorder = _core.ReplayRecorder(self._soccer._batch, 0, self.meta)
        self._dirty = True

    def stepped(self, over: bool) -> None:
        if self._recorder is None:
            raise ValueError("call reset() on the RecordReplay wrapper before step()")
        self._recorder.record(self._soccer._batch, 0, self._soccer._actions)
        if over:
            self._flush()

    def path(self) -> Path:
        if "{episode" in self.path_template:
            return Path(self.path_template.format(episode=self.episode))
        return Path(self.path_template)

    def _flush(self) -> None:
        if self._recorder is not None and self._dirty:
            path = self.path()
            self._recorder.replay().save(path)
            self.saved.append(path)
            self._dirty = False

    def replay(self) -> Replay | None:
        return None if self._recorder is None else Replay(self._recorder.replay())

    def close(self) -> None:
        # A game cut short is still a valid (shorter) replay.
        if self._recorder is not None and self._recorder.cycles > 0:
            self._flush()
        self._recorder = None


class _RecordingAccess:
    """What both recording wrappers offer: the files written and the game so far."""

    _rec: _Recording

    @property
    def saved(self) -> list[Path]:
        return self._rec.saved

    def replay(self) -> Replay | None:
        return self._rec.replay()


class RecordReplay(_RecordingAccess, BaseParallelWrapper):
    """Records every game of a sos-soccer ParallelEnv to a replay file.

    ``path`` may contain ``{episode}`` (0, 1, ...) to keep one file per game;
    otherwise each game replaces the file. The file is written at the final
    whistle, and on ``close()`` or the next ``reset()`` for a game cut short.
    ``saved`` lists the files written; ``replay()`` gives the game so far.
    """

    def __init__(self, env: Any, path: str | Path, meta: dict[str, str] | None = None):
        super().__init__(env)
        self._rec = _Recording(env, path, meta)

    def reset(self, seed: int | None = None, options: dict | None = None):
        out = self.env.reset(seed=seed, options=options)
        self._rec.started()
        return out

    def step(self, actions):
        out = self.env.step(actions)
        self._rec.stepped(over=not self.env.agents)
        return out

    def close(self) -> None:
        self._rec.close()
        self.env.close()


class RecordTeamReplay(_RecordingAccess, gym.Wrapper):
    """``RecordReplay`` for the Gymnasium ``SoccerTeamEnv``: both teams' actions are recorded."""

    def __init__(self, env: gym.Env, path: str | Path, meta: dict[str, str] | None = None):
        super().__init__(env)
        self._rec = _Recording(env, path, meta)

    def reset(self, **kwargs):
        out = self.env.reset(**kwargs)
        self._rec.started()
        return out

    def step(self, action):
        out = self.env.step(action)
        self._rec.stepped(over=bool(out[2] or out[3]))
        return out

    def close(self):
        self._rec.close()
        return self.env.close()


def record_game(
    path: str | Path,
    home: Any = "chase",
    away: Any = "random",
    seed: int = 0,
    meta: dict[str, str] | None = None,
    **options: Any,
) -> Replay:
    """Plays one whole game between two bots (names or objects with ``act``) and
    records it to ``path``. ``options`` are the env's config options (``scenario=``
    included: a scenario's game, its early end the replay's last cycle)."""
    from sos_soccer_env.envs.parallel import parallel_env
    from sos_soccer_env.teams.bots import make_bot

    env = parallel_env(**options)
    teams = {}
    labels = {}
    for side, bot in (("home", home), ("away", away)):
        labels[side] = bot if isinstance(bot, str) else type(bot).__name__
        if isinstance(bot, str):
            bot = make_bot(
                bot, normalize=env.config["normalize"], max_distance=env.config["max_distance"]
            )
        teams[side] = bot
    rec = RecordReplay(env, path, {**labels, **(meta or {})})
    obs, _ = rec.reset(seed=seed)
    for i, bot in enumerate(teams.values()):
        reset = getattr(bot, "reset", None)
        if reset is not None:
            try:
                reset(seed=seed + i)
            except TypeError:
                reset()
    while env.agents:
        actions = {}
        for side, bot in teams.items():
            names = [a for a in env.possible_agents if a.startswith(side)]
            act = np.asarray(bot.act(np.stack([obs[a] for a in names])), dtype=np.float32)
            actions.update(zip(names, act))
        obs, *_ = rec.step(actions)
    rec.close()
    return load(rec.saved[-1])


# -- command line -----------------------------------------------------------------


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m sos_soccer_env.media.replay",
        description="Record, check, view and export sos-soccer replays.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record", help="play a game between two bots and record it")
    r.add_argument("out", help="replay file to write (.gz: compressed)")
    r.add_argument("--home", default="chase", help="home bot: still, random, chase (default chase)")
    r.add_argument("--away", default="random", help="away bot (default random)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--max-cycles", type=int, default=None)
    r.add_argument("--players-per-team", type=int, default=None)
    r.add_argument("--scenario", default=None, help="an academy scenario (docs/academy.md)")
    v = sub.add_parser("verify", help="re-simulate a replay and check it bit for bit")
    v.add_argument("file")
    i = sub.add_parser("info", help="print what a replay holds")
    i.add_argument("file")
    h = sub.add_parser("html", help="write the self-contained web viewer page")
    h.add_argument("file")
    h.add_argument("out", help="HTML file to write")
    m = sub.add_parser("video", help="export a GIF or MP4")
    m.add_argument("file")
    m.add_argument("out", help=".gif (Pillow) or .mp4 (imageio-ffmpeg)")
    m.add_argument("--fps", type=float, default=None, help="default: real time (1000 / cycle_ms)")
    m.add_argument("--width", type=int, default=640)
    m.add_argument("--height", type=int, default=440)
    m.add_argument("--every", type=_positive_int, default=1, help="keep every n-th cycle")
    a = p.parse_args(argv)
    try:
        if a.command == "record":
            opts = {}
            if a.max_cycles is not None:
                opts["max_cycles"] = a.max_cycles
            if a.players_per_team is not None:
                opts["players_per_team"] = a.players_per_team
            if a.scenario is not None:
                opts["scenario"] = a.scenario
            rep = record_game(a.out, a.home, a.away, seed=a.seed, **opts)
            print(f"wrote {a.out}: {rep!r}")
        elif a.command == "verify":
            report = verify(a.file)
            print(f"{a.file}: reproduces bit for bit: {json.dumps(report)}")
        elif a.command == "info":
            rep = load(a.file)
            kinds: dict[str, int] = {}
            for e in rep.events:
                kinds[e["kind"]] = kinds.get(e["kind"], 0) + 1
            print(repr(rep))
            print(json.dumps({"meta": rep.meta, "events": kinds, "result": rep.result}, indent=2))
        elif a.command == "html":
            print(f"wrote {write_html(a.file, a.out)}")
        elif a.command == "video":
            out = save_video(
                a.file, a.out, fps=a.fps, width=a.width, height=a.height, every=a.every
            )
            print(f"wrote {out}")
    except (ValueError, OSError, ImportError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
