"""The phases of a command, each announced by a progress line and timed.

``with phases("oracle", "fitting θ*"):`` prints ``lbcl-mj: oracle: fitting θ* …`` when the
phase starts and ``lbcl-mj: oracle: 9.3 s`` (with any note, e.g. "from the cache") when it
ends; :meth:`Phases.summary` is the one line of every duration at the end. Without a stream
it only times (what the library's callers and the tests get); with ``verbose`` False only the
phases opened with ``announce=True`` (a long wait the user should hear of) print their start.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TextIO


def process_age() -> float:
    """Seconds since this process started (its start-up and imports included); 0 where the
    system does not say (Linux's /proc does)."""
    try:
        with open("/proc/self/stat") as fh:
            start_ticks = float(fh.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as fh:
            uptime = float(fh.read().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return 0.0


PROCESS_START = time.perf_counter() - process_age()  # on the perf_counter clock


@dataclass
class Phases:
    stream: TextIO | None = None  # where the progress lines go (None: nowhere)
    durations: dict[str, float] = field(default_factory=dict)  # [s] per phase, in order
    notes: dict[str, str] = field(default_factory=dict)
    started: float = PROCESS_START  # the total is the process's wall time, start-up included
    verbose: bool = True  # every phase's start and end lines (else only the announced starts)

    def say(self, text: str) -> None:
        if self.stream is not None:
            print(f"lbcl-mj: {text}", file=self.stream, flush=True)

    @contextmanager
    def __call__(self, name: str, what: str, announce: bool = False) -> Iterator[Phases]:
        """Time the block as phase ``name``; ``what`` says what it does (always, when
        ``announce``)."""
        if self.verbose or announce:
            self.say(f"{name}: {what} …")
        t0 = time.perf_counter()
        try:
            yield self
        finally:
            self.durations[name] = self.durations.get(name, 0.0) + time.perf_counter() - t0
            note = f" ({self.notes[name]})" if name in self.notes else ""
            if self.verbose:
                self.say(f"{name}: {self.durations[name]:.1f} s{note}")

    def note(self, name: str, text: str) -> None:
        """A word on phase ``name`` for its end line and the summary (e.g. "from the cache")."""
        self.notes[name] = f"{self.notes[name]}; {text}" if name in self.notes else text

    def summary(self) -> str:
        """Every phase's duration and the total since the process started, on one line."""
        parts = [
            f"{name} {dt:.1f} s" + (f" ({self.notes[name]})" if name in self.notes else "")
            for name, dt in self.durations.items()
        ]
        total = time.perf_counter() - self.started
        return "time: " + ", ".join(parts) + f"; total {total:.1f} s"
