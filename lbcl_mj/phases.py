"""The phases of a command, each announced by a progress line and timed.

``with phases("oracle", "fitting θ*"):`` prints ``lbcl-mj: oracle: fitting θ* …`` when the
phase starts and ``lbcl-mj: oracle: 9.3 s`` (with any note, e.g. "from the cache") when it
ends; :meth:`Phases.summary` is the one line of every duration at the end. Without a stream
it only times (what the library's callers and the tests get).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TextIO


@dataclass
class Phases:
    stream: TextIO | None = None  # where the progress lines go (None: nowhere)
    durations: dict[str, float] = field(default_factory=dict)  # [s] per phase, in order
    notes: dict[str, str] = field(default_factory=dict)
    started: float = field(default_factory=time.perf_counter)

    def say(self, text: str) -> None:
        if self.stream is not None:
            print(f"lbcl-mj: {text}", file=self.stream, flush=True)

    @contextmanager
    def __call__(self, name: str, what: str) -> Iterator[Phases]:
        """Time the block as phase ``name``; ``what`` says what it does."""
        self.say(f"{name}: {what} …")
        t0 = time.perf_counter()
        try:
            yield self
        finally:
            self.durations[name] = self.durations.get(name, 0.0) + time.perf_counter() - t0
            note = f" ({self.notes[name]})" if name in self.notes else ""
            self.say(f"{name}: {self.durations[name]:.1f} s{note}")

    def note(self, name: str, text: str) -> None:
        """A word on phase ``name`` for its end line and the summary (e.g. "from the cache")."""
        self.notes[name] = text

    def summary(self) -> str:
        """Every phase's duration and the total since the start, on one line."""
        parts = [
            f"{name} {dt:.1f} s" + (f" ({self.notes[name]})" if name in self.notes else "")
            for name, dt in self.durations.items()
        ]
        total = time.perf_counter() - self.started
        return "time: " + ", ".join(parts) + f"; total {total:.1f} s"
