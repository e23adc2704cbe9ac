"""The start of every academy scenario, drawn by the project's renderer (docs/academy.md).

    .venv/bin/python docs/academy_images.py [--out DIR]

Writes DIR/academy-NAME.png for each of ``sos_soccer_env.scenario_names()`` (DIR:
default docs/images, where the committed copies are): the scenario's start without
its jitter (every seed moves it by up to the scenario's jitter), home in red,
attacking to the right.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from PIL import Image

import sos_soccer_env

DOCS = Path(__file__).resolve().parent
SIZE = (360, 240)


def draw(name: str, out: Path) -> Path:
    scenario = sos_soccer_env.get_scenario(name)
    options = {"start_jitter": 0.0}
    start = scenario["config"].get("start")
    if start is not None:
        options["start"] = {**start, "ball_jitter": 0.0}
    env = sos_soccer_env.parallel_env(render_mode="rgb_array", scenario=name, **options)
    env.render_size = SIZE
    env.reset(seed=0)
    path = out / f"academy-{name}.png"
    Image.fromarray(env.render()).save(path, optimize=True)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DOCS / "images")
    out = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    for name in sos_soccer_env.scenario_names():
        print(draw(name, out))


if __name__ == "__main__":
    main()
