"""The license file is the one pyproject names, and the citation file cites this version and
the paper by its DOI."""

from __future__ import annotations

import re
import tomllib

from conftest import REPO


def test_license_and_citation_agree_with_the_package():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"
    assert (REPO / "LICENSE").read_text().startswith("MIT License\n")
    cff = (REPO / "CITATION.cff").read_text()
    assert re.search(r"^cff-version: 1\.2\.0$", cff, re.M)
    assert re.search(rf"^version: {re.escape(project['version'])}$", cff, re.M)
    assert "doi: 10.48550/arXiv.2505.10678" in cff  # the paper (arXiv's DOI)
    assert "10.48550/arXiv.2505.10678" in (REPO / "README.md").read_text()
