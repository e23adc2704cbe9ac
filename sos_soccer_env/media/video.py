"""Export frames as a GIF (Pillow) or an MP4 (imageio-ffmpeg): a replay or a live rollout.

::

    from sos_soccer_env.media.video import save_video
    save_video(replay, "game.gif")                         # a loaded Replay, real time
    env = sos_soccer_env.parallel_env(render_mode="rgb_array")
    frames = [...env.render() after each step...]
    save_video(frames, "rollout.mp4", fps=10)              # any RGB uint8 frames

A replay file straight to a video: ``sos_soccer_env.media.replay.save_video(path, out)``
(this module knows frames, not files of games). Needs the optional extra
``pip install '.[video]' in the sos-soccer checkout``.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

GIF_SUFFIXES = (".gif",)
FFMPEG_SUFFIXES = (".mp4", ".webm", ".mkv", ".avi", ".mov")


def save_video(
    source: Any,
    path: str | Path,
    fps: float | None = None,
    width: int = 640,
    height: int = 440,
    every: int = 1,
) -> Path:
    """Writes ``source`` as a video and returns the path.

    ``source``: a ``Replay`` (anything with ``iter_frames`` and ``config``) or an
    iterable of RGB uint8 frames (height, width, 3), e.g. ``env.render()`` results;
    for a replay file use ``media.replay.save_video``. The format
    follows the suffix of ``path``: ``.gif`` or one of ``.mp4 .webm .mkv .avi .mov``.
    ``fps`` defaults to real time for a replay (1000 / cycle_ms, i.e. 5) and to
    5 for frames; with ``every`` > 1 only every n-th cycle is kept (and real
    time divides by n). The file is replaced only once it is complete.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in GIF_SUFFIXES + FFMPEG_SUFFIXES:
        raise ValueError(
            f"cannot tell the video format of {str(path)!r}: use .gif, "
            + ", ".join(FFMPEG_SUFFIXES)
        )
    if isinstance(source, (str, bytes, os.PathLike)):
        raise ValueError(
            f"save_video takes a Replay or RGB frames, not the file name {str(source)!r}: "
            "for a replay file use sos_soccer_env.media.replay.save_video(path, out)"
        )
    if not isinstance(every, numbers.Integral) or isinstance(every, bool) or every < 1:
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    every = int(every)
    if hasattr(source, "iter_frames"):  # a Replay
        if fps is None:
            fps = 1000.0 / source.config["cycle_ms"] / every
        frames: Iterable[np.ndarray] = source.iter_frames(width, height, every)
    else:
        frames = (f for k, f in enumerate(source) if k % every == 0)
    fps = 5.0 if fps is None else float(fps)
    if not (fps > 0 and np.isfinite(fps)):
        raise ValueError(f"fps must be a number > 0, got {fps}")
    frames = _checked(frames)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        if suffix in GIF_SUFFIXES:
            count = _write_gif(frames, tmp, fps)
        else:
            count = _write_ffmpeg(frames, tmp, fps)
        if count == 0:
            raise ValueError("no frames to write")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _checked(frames: Iterable[Any]):
    shape = None
    for k, f in enumerate(frames):
        a = np.asarray(f)
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
            raise ValueError(
                f"frame {k} has dtype {a.dtype} and shape {a.shape}: "
                "frames must be RGB uint8 arrays (height, width, 3)"
            )
        if shape is None:
            shape = a.shape
        elif a.shape != shape:
            raise ValueError(f"frame {k} has shape {a.shape}, the first frame {shape}")
        yield a


def _write_gif(frames: Iterable[np.ndarray], path: Path, fps: float) -> int:
    try:
        from PIL import Image
    except ImportError as e:
        raise ImportError(
            "GIF export needs Pillow: pip install '.[video]' in the sos-soccer checkout "
            "(or pip install pillow)"
        ) from e
    images = []
    palette = None
    for f in frames:
        img = Image.fromarray(f)
        # One palette for the whole clip (from the first frame): fast and flicker-free.
        if palette is None:
            palette = img.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
        images.append(img.quantize(palette=palette, dither=Image.Dither.NONE))
    if not images:
        return 0
    duration = max(20, round(1000.0 / fps))
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=duration,
        loop=0,
        optimize=False,
    )
    return len(images)


def _write_ffmpeg(frames: Iterable[np.ndarray], path: Path, fps: float) -> int:
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401 - the ffmpeg binary imageio uses
    except ImportError as e:
        raise ImportError(
            f"{path.suffix} export needs imageio and imageio-ffmpeg: "
            "pip install '.[video]' in the sos-soccer checkout; or write a .gif (Pillow only)"
        ) from e
    count = 0
    writer = imageio.get_writer(
        str(path), fps=fps, macro_block_size=1, quality=8, ffmpeg_log_level="error"
    )
    try:
        for f in frames:
            # yuv420p needs even sides: pad by a row or column of the edge colour.
            h, w = f.shape[:2]
            if h % 2 or w % 2:
                f = np.pad(f, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
            writer.append_data(f)
            count += 1
    finally:
        writer.close()
    return count


__all__ = ["save_video"]
