"""A taken output name or a full disk (reliability class 6): refused before any work when a
folder takes a file's name, and a write that fails is one line naming the path and the cause,
with the earlier file intact and nothing partial left."""

from __future__ import annotations

import errno
import os

import pytest

from lbcl_mj.cli import main
from lbcl_mj.errors import OutputError
from lbcl_mj.io import write_text


def test_a_folder_where_a_run_writes_a_file_is_refused_before_the_run(tmp_path, capsys):
    out = tmp_path / "o"
    (out / "series.npz").mkdir(parents=True)
    assert main(["run", "arm/circular", "--duration", "0.5", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "series.npz there is a folder" in err and "Traceback" not in err
    assert not (out / "results.json").exists()  # nothing ran


@pytest.mark.parametrize(
    ("args", "taken"),
    [
        (["compare", "arm/circular", "--duration", "0.5", "--laws", "alg1"], "where_data.png"),
        (["compare", "arm/circular", "--duration", "0.5", "--laws", "alg1"], "report.html"),
        (["margin-study", "--seeds", "1"], "margin.csv"),
        (["robustness-study", "--seeds", "1"], "robustness.md"),
        (["reproduce", "--seeds", "1"], "tables.json"),
        (["tune", "arm/circular", "--rescan"], "tuning.csv"),
        (["sweep", "arm/circular", "--seeds", "1"], "summary.md"),
    ],
)
def test_a_study_whose_output_name_is_a_folder_is_refused_before_any_run(
    tmp_path, capsys, args, taken
):
    out = tmp_path / "o"
    (out / taken).mkdir(parents=True)
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{taken} there is a folder" in err and "Traceback" not in err
    assert not (out / "jobs").exists() and not (out / "runs").exists()  # nothing ran


def test_the_compare_file_list_is_what_a_comparison_writes():
    from lbcl_mj.report.compare import FIGURES, FILES

    assert set(FIGURES) <= {f.removesuffix(".png") for f in FILES}
    assert "series.npz" in FILES and "report.html" in FILES


def test_a_failed_write_names_the_path_and_keeps_the_earlier_file(tmp_path, monkeypatch):
    path = tmp_path / "summary.md"
    write_text(path, "earlier")

    def full(src, dst):  # the rename of a finished temporary file onto a full disk
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(OutputError, match=r"summary.md: not written \(No space left on device\)"):
        write_text(path, "new")
    monkeypatch.undo()
    assert path.read_text() == "earlier"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.md"]  # no temporary file left
