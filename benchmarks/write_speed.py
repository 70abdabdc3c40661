"""``make bench``: run the benchmarks and write their output into docs/speed.md.

Runs ``bench_targets.py``, ``bench_run.py`` and ``bench_main_job.py`` one after the other, each
in its own process (their output shown as it comes), and replaces the part of docs/speed.md
between the markers ``<!-- bench:begin -->`` and ``<!-- bench:end -->`` with what they
printed, headed by the commit, the date and the machine (CPU model, cores, memory). The rest of
the page — figures measured by other commands, each named beside its table — is left as it
is. The page is written atomically and only when every benchmark succeeded: a failed or
interrupted ``make bench`` leaves the page as it was. ``--no-write`` only prints.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
from pathlib import Path

from lbcl_mj.io import write_text

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "speed.md"
BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"
SCRIPTS = ("bench_targets.py", "bench_run.py", "bench_main_job.py")


def machine() -> str:
    """CPU model, cores and memory of this machine, in words."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
        mem_kb = next(
            int(line.split()[1])
            for line in Path("/proc/meminfo").read_text().splitlines()
            if line.startswith("MemTotal")
        )
        memory = f", {mem_kb / 2**20:.0f} GiB"
    except (OSError, StopIteration, ValueError):
        memory = ""
    return f"{model}, {os.cpu_count()} cores{memory}"


def commit() -> str:
    """The checkout's commit (short), marked when the tree has uncommitted changes."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except OSError:
        return "unknown commit"
    return (head or "unknown commit") + (" with uncommitted changes" if dirty else "")


def run(script: str) -> str:
    """One benchmark's output, shown as it comes; raises if it fails."""
    proc = subprocess.Popen(
        [sys.executable, str(ROOT / "benchmarks" / script)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        text=True,
    )
    lines = []
    assert proc.stdout is not None
    for line in proc.stdout:
        sys.stdout.write(line)
        sys.stdout.flush()
        lines.append(line)
    if proc.wait() != 0:
        raise SystemExit(f"{script} failed (exit {proc.returncode}): docs/speed.md not written")
    return "".join(lines).rstrip()


def section(outputs: dict[str, str]) -> str:
    """The generated part of the page."""
    when = datetime.date.today().isoformat()
    parts = [
        BEGIN,
        f"Written by `make bench` on {when}, commit {commit()}, on {machine()}. Each benchmark's "
        "own output; its docstring says what each row measures and against which floor.",
        "",
    ]
    for script, text in outputs.items():
        parts += [f"`python benchmarks/{script}`:", "", "```text", text, "```", ""]
    parts.append(END)
    return "\n".join(parts)


def rewrite(page: str, generated: str) -> str:
    """``page`` with its generated part replaced (appended when it has none)."""
    if BEGIN in page and END in page:
        head, rest = page.split(BEGIN, 1)
        return head + generated + rest.split(END, 1)[1]
    return page.rstrip() + "\n\n" + generated + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-write", action="store_true", help="print only; leave the page")
    args = ap.parse_args()
    outputs = {script: run(script) for script in SCRIPTS}
    if not args.no_write:
        write_text(PAGE, rewrite(PAGE.read_text(encoding="utf-8"), section(outputs)))
        print(f"wrote {PAGE.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
