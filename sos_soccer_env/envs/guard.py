"""One caller at a time: an env's step and reset fill shared buffers before the match
steps (and release the GIL while it does), so two threads inside one env at once would
mix their actions. A second caller gets a named error instead and changes nothing."""

from __future__ import annotations

import threading


class OneCallerAtATime:
    """``with guard:`` around a call that must not overlap another on the same env.

    Not reentrant and not blocking: a caller that finds it taken raises RuntimeError
    at once, before touching anything."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._owner: int | None = None

    def __enter__(self) -> None:
        if not self._lock.acquire(blocking=False):
            if self._owner == threading.get_ident():
                raise RuntimeError(
                    "this env was called again from inside its own step() or reset() "
                    "(for example from a policy or a callback): finish the call first"
                )
            raise RuntimeError(
                "this env is being stepped by another thread; envs are not thread-safe: "
                "give each thread its own env"
            )
        self._owner = threading.get_ident()

    def __exit__(self, *exc: object) -> None:
        self._owner = None
        self._lock.release()

    def __reduce__(self):
        # A copied env (pickle, deepcopy) gets a guard of its own, free.
        return (OneCallerAtATime, ())
