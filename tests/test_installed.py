"""lbcl-mj installed as a package, not from the checkout: a wheel built from a copy of the
checkout, installed into a fresh environment, runs from an empty folder with the shipped
models and scenarios (interpreted, ``LBCL_MJ_NO_JIT=1``: the packaging is what is tested, and
a compile would cost the suite ≈ 100 s of a core) — and, in the slow tests, its first compiled
run compiles once, caches beside the installed package and reports the compile apart from the
loop's wall time.

The fresh environment borrows the test environment's third-party packages (numpy, mujoco, pin
…) through a ``.pth`` line instead of downloading them again; lbcl-mj itself comes only from
the wheel (the checkout's editable hook is not a site folder there, so it is not run).

The build (and, when the slow test is selected, the first compiled run) start when pytest has
collected the tests (:class:`Early`, from ``conftest.py``), so the suite's other tests run
meanwhile; under pytest-xdist the fixture starts them in the worker that needs them."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import threading
import venv
from pathlib import Path

import pytest
from conftest import REPO

IGNORE = shutil.ignore_patterns(
    ".venv",
    ".git",
    "out",
    "build",
    "__pycache__",
    "*.egg-info",
    ".pytest_cache",
    ".ruff_cache",
    "*.rrd",
)
DURATION = "60"  # [s] of simulation: ≈ 0.5 s of loop, long enough to time within 10 %


def _purelib(prefix: Path) -> Path:
    return Path(sysconfig.get_path("purelib", vars={"base": str(prefix), "platbase": str(prefix)}))


class Early:
    """The wheel built and installed and, with ``cold``, its first compiled run — the compile,
    ≈ 100 s of one core — started on a thread when pytest has collected this module's tests
    (``conftest.py``), so that the rest of the suite runs beside it instead of after it; the
    fixture waits for it."""

    def __init__(self, cold: bool) -> None:
        self.cold = cold
        self.folder = Path(tempfile.mkdtemp(prefix="lbcl_mj_wheel_"))
        self.proc: subprocess.Popen | None = None
        self.result: tuple | BaseException | None = None
        self.thread = threading.Thread(target=self._prepare, daemon=True)
        self.thread.start()

    def _prepare(self) -> None:
        try:
            bin_dir, env = _install(self.folder)
            folder = self.folder / "run"
            folder.mkdir()
            first = None
            if self.cold:
                self.proc = _start(bin_dir, env, folder, *RUN, "--out", "cold")
                first = _finish(self.proc)
            self.result = (bin_dir, env, folder, first)
        except BaseException as exc:  # handed to the fixture, which raises it in the test
            self.result = exc

    def wait(self) -> tuple[Path, dict[str, str], Path, subprocess.CompletedProcess | None]:
        self.thread.join()
        if isinstance(self.result, BaseException):
            raise self.result
        return self.result

    def stop(self) -> None:
        """At the session's end: a first run still going (the test was never reached) is
        killed, and the folder removed."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
        self.thread.join(timeout=30)
        shutil.rmtree(self.folder, ignore_errors=True)


STARTED: list[Early] = []  # the one started, by conftest.py or by the fixture


def start(cold: bool = False) -> Early:
    """The session's :class:`Early`, started on the first call (with the compiled first run
    when ``cold``)."""
    if not STARTED:
        STARTED.append(Early(cold))
    return STARTED[0]


def _install(tmp: Path) -> tuple[Path, dict[str, str]]:
    """(bin folder of a fresh environment with the wheel installed, its environment)."""
    src = tmp / "src"
    shutil.copytree(REPO, src, ignore=IGNORE)
    wheels = tmp / "wheels"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(wheels),
            str(src),
        ],
        check=True,
        cwd=tmp,
        capture_output=True,
    )
    env_dir = tmp / "env"
    venv.create(env_dir, with_pip=False)
    site = _purelib(env_dir)
    ours = _purelib(Path(sys.prefix))
    (site / "00_deps.pth").write_text(f"{ours}\n")  # numpy, mujoco, pin …: not lbcl_mj
    for pth in ours.glob("*.pth"):  # packages that set themselves up by .pth (cmeel: pin)
        if "lbcl_mj" not in pth.name:
            shutil.copy(pth, site / pth.name)
    (wheel,) = wheels.glob("lbcl_mj-*.whl")
    py = env_dir / "bin" / "python"
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
        check=True,
        capture_output=True,
    )
    env = {**os.environ, "HOME": str(tmp / "home"), "LBCL_MJ_CACHE": str(tmp / "cache")}
    env.pop("PYTHONPATH", None)
    env.pop("NUMBA_CACHE_DIR", None)  # numba's cache: beside the installed package, empty
    return env_dir / "bin", env


def _start(bin_dir: Path, env: dict[str, str], folder: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(bin_dir / "lbcl-mj"), *args],
        cwd=folder,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _finish(proc: subprocess.Popen) -> subprocess.CompletedProcess:
    out, err = proc.communicate(timeout=600)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


RUN = ("run", "scenarios/arm/circular.toml", "--duration", DURATION)


@pytest.fixture(scope="module")
def installed() -> tuple[Path, dict[str, str], Path, subprocess.CompletedProcess | None]:
    """(bin folder of the fresh environment, its environment variables, the folder of the
    runs, the first compiled run's process or None) — started early by conftest.py, or here."""
    return start().wait()


def lbcl(installed, folder: Path, *args: str, **env: str) -> subprocess.CompletedProcess:
    bin_dir, base = installed[:2]
    return _finish(_start(bin_dir, {**base, **env}, folder, *args))


def _where(bin_dir: Path, env: dict[str, str], folder: Path) -> tuple[str, str]:
    """(the package's file, the shipped files' root) as the installed environment sees them."""
    code = "import lbcl_mj, lbcl_mj.shipped as s; print(lbcl_mj.__file__); print(s.root())"
    where = subprocess.run(
        [str(bin_dir / "python"), "-c", code],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    package, root = where.stdout.split()
    return package, root


def test_wheel_runs_from_an_empty_folder_with_its_shipped_files(installed):
    bin_dir, env, tmp_path, _ = installed
    package, root = _where(bin_dir, env, tmp_path)
    assert str(REPO) not in package and root.endswith("lbcl_mj/_shipped")
    assert len(list(Path(root, "scenarios", "paper").glob("*.toml"))) == 4
    assert Path(root, "scenarios", "arm", "circular.record.json").is_file()  # package data too
    short = ("run", "scenarios/arm/circular.toml", "--duration", "0.5", "--out", "short")
    proc = lbcl(installed, tmp_path, *short, LBCL_MJ_NO_JIT="1")
    assert proc.returncode == 0, proc.stderr
    assert "compiling" not in proc.stderr  # interpreted: nothing of the step compiles
    result = json.loads((tmp_path / "short" / "results.json").read_text())
    assert result["step_compiled"] is False and 0 < result["rms_e"] < 1  # [rad]
    truth = lbcl(installed, tmp_path, "check-truth", LBCL_MJ_NO_JIT="1")
    assert truth.returncode == 0, truth.stderr
    said = truth.stdout + truth.stderr  # the shipped model by its shipped name
    assert said.startswith("models/scene_arm2dof.xml") and "site-packages" not in said


@pytest.mark.slow
def test_wheel_compiles_once_and_times_the_compile_apart(installed):
    bin_dir, env, tmp_path, cold_proc = installed
    if cold_proc is None:  # the build was started without it (only the fast test selected)
        cold_proc = lbcl(installed, tmp_path, *RUN, "--out", "cold")
    package, _ = _where(bin_dir, env, tmp_path)
    assert str(REPO) not in package
    runs = []
    for name in ("cold", "warm1", "warm2", "warm3"):  # the cold one ran first (Early)
        proc = cold_proc if name == "cold" else lbcl(installed, tmp_path, *RUN, "--out", name)
        assert proc.returncode == 0, proc.stderr
        runs.append((proc, json.loads((tmp_path / name / "results.json").read_text())))
    (first, cold), (second, warm) = runs[:2]
    # numba's own record, not a time: the cold run compiled the step, the warm ones loaded it
    assert "compiling, once" in first.stderr and cold["step_compiled"] is True  # it compiled …
    assert "compiling" not in second.stderr and warm["step_compiled"] is False  # … once
    assert all(r["step_compiled"] is False for _, r in runs[1:])
    assert all(r["rms_e"] == cold["rms_e"] for _, r in runs)  # and the same numbers
    print(f"compile {cold['compile_s']:.1f} s; wall {cold['wall_s']:.3f} s")
    truth = lbcl(installed, tmp_path, "check-truth")
    assert truth.returncode == 0, truth.stderr
    said = truth.stdout + truth.stderr  # the shipped model by its shipped name
    assert said.startswith("models/scene_arm2dof.xml") and "site-packages" not in said
