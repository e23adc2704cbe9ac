"""The learning rate over a run: constant, or falling linearly to zero at its end.

A linear decay is PPO's usual schedule (Schulman et al. 2017, CleanRL's
``anneal_lr``, the MAPPO paper's code): the late updates get small, so a run
ends on a policy that has stopped moving instead of drifting in and out of
beating its opponent (docs/rl-baselines.md, section 5). A run ends at
``--timesteps`` or at ``--time-budget`` seconds of training, whichever comes
first, so its progress is the larger of the two fractions: with a time budget
the schedule follows the training clock, and the rate reaches zero when the
run stops.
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
    """``schedule`` ("constant" or "linear") from ``initial``; ``value`` is the rate
    now, set from the run's progress by ``update``. Called with anything (SB3 calls
    its schedules with the progress remaining by timesteps), it returns ``value``:
    so one object serves SB3's ``lr_schedule`` and MAPPO's optimizer."""

    def __init__(self, initial: float, schedule: str = "constant"):
        if schedule not in SCHEDULES:
            raise ValueError(
                f"--lr-schedule must be one of {', '.join(SCHEDULES)}, got {schedule!r}"
            )
        self.initial = initial
        self.schedule = schedule
        self.value = initial

    def update(self, progress: float) -> float:
        if self.schedule == "linear":
            self.value = self.initial * (1.0 - progress)
        return self.value

    def __call__(self, _progress_remaining: float = 0.0) -> float:
        return self.value
