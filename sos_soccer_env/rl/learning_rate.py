"""The learning rate over a run: constant, or falling linearly towards zero.

A linear decay is a usual PPO schedule (Schulman et al. 2017; CleanRL's
``anneal_lr``; optional in the MAPPO paper's code). It aims at the drift of
docs/rl-baselines.md, section 5 (policies that beat chase and then lose it):
the late updates get small. As in CleanRL, each update's rate comes from the
run's progress before its rollout, so the first update has the full rate. A
run ends at ``--timesteps`` or at ``--time-budget`` seconds of training,
whichever comes first, so its progress is the larger of the two fractions:
with a time budget the schedule follows the training clock. A ``--resume``
with a larger budget recomputes the progress against the new end, so the
rate rises again to what the longer run would have there.
"""

from __future__ import annotations

SCHEDULES = ("constant", "linear")


def run_progress(timesteps: int, total_timesteps: int, trained_s: float,
                 time_budget: float | None) -> float:  # fmt: skip
    """The fraction of the run done, in [0, 1]: steps of ``total_timesteps``, or
    training seconds of ``time_budget``, whichever is further."""
    done = timesteps / total_timesteps
    if time_budget:
        done = max(done, trained_s / time_budget)
    return min(1.0, max(0.0, done))


class LearningRate:
    """``schedule`` ("constant" or "linear") from ``initial`` over a run of
    ``total_timesteps`` or ``time_budget`` training seconds; ``value`` is the rate
    now, set by ``update`` (from a progress) or ``at`` (from the run's steps and
    training seconds). Called with anything (SB3 calls its schedules with the
    progress remaining by timesteps), it returns ``value``: so one object serves
    SB3's ``lr_schedule`` and MAPPO's optimizer."""

    def __init__(self, initial: float, schedule: str = "constant",
                 total_timesteps: int = 1, time_budget: float | None = None):  # fmt: skip
        if schedule not in SCHEDULES:
            raise ValueError(
                f"--lr-schedule must be one of {', '.join(SCHEDULES)}, got {schedule!r}"
            )
        self.initial = initial
        self.schedule = schedule
        self.total_timesteps = total_timesteps
        self.time_budget = time_budget
        self.value = initial

    def update(self, progress: float) -> float:
        if self.schedule == "linear":
            self.value = self.initial * (1.0 - progress)
        return self.value

    def at(self, timesteps: int, trained_s: float) -> float:
        """The rate for a run ``timesteps`` and ``trained_s`` seconds of training in."""
        return self.update(
            run_progress(timesteps, self.total_timesteps, trained_s, self.time_budget)
        )

    def __call__(self, _progress_remaining: float = 0.0) -> float:
        return self.value
