"""Build step only (everything else is in pyproject.toml): an installed package carries a copy
of the top-level models/ and scenarios/ in lbcl_mj/_shipped/ (lbcl_mj/shipped.py)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


class BuildWithShipped(build_py):
    def run(self) -> None:
        super().run()
        for kind in ("models", "scenarios"):
            target = Path(self.build_lib) / "lbcl_mj" / "_shipped" / kind
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(HERE / kind, target)


setup(cmdclass={"build_py": BuildWithShipped})
