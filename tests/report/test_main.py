"""`python -m multilift.report`: nothing to report, or a cut file, exits non-zero naming it;
the other folders are still reported."""

import pytest

from multilift.report.__main__ import main
from multilift.report.csv_files import MalformedFile, read_csv
from tests.report.synthetic import make_cell, run


def _cut_run(root):
    """A run folder whose metrics.csv was cut mid-row (the trainer killed while writing)."""
    folder = make_cell(root, "critic", "local", 0)
    text = (folder / "metrics.csv").read_text()
    (folder / "metrics.csv").write_text(text[: text.rindex(",")])  # 2 of its 3 fields
    (folder / "cell.json").unlink()  # a plain run folder, not a cell
    return folder


def test_a_cut_metrics_file_is_named(tmp_path):
    folder = _cut_run(tmp_path)
    with pytest.raises(MalformedFile, match=f"{folder / 'metrics.csv'}: the last line has no"):
        read_csv(folder / "metrics.csv")
    text = (folder / "metrics.csv").read_text()
    (folder / "metrics.csv").write_text(text + "\n")  # cut, then a newline: a short row
    with pytest.raises(MalformedFile, match=r"metrics.csv: row 4 has 2 fields, the header 3"):
        read_csv(folder / "metrics.csv")


def test_nothing_to_report_exits_non_zero_after_the_others(tmp_path, capsys):
    good = make_cell(tmp_path / "sweep", "critic", "local", 0, {"setpoint": [run(0.1, 5.0)]})
    (tmp_path / "empty").mkdir()
    cut = _cut_run(tmp_path / "runs")
    folders = [tmp_path / "missing", tmp_path / "empty", cut, good.parent]
    with pytest.raises(SystemExit) as exit_info:
        main([*map(str, folders), "--out", str(tmp_path / "out")])
    message = str(exit_info.value)
    assert f"{tmp_path / 'missing'}: no such folder" in message
    assert f"{tmp_path / 'empty'}: no study, no ablation cells and no metrics.csv" in message
    assert f"{cut / 'metrics.csv'}: the last line has no newline" in message
    assert (tmp_path / "out" / "critic" / "table.md").exists()  # the sweep was still reported
    with pytest.raises(SystemExit, match="empty: no study"):
        main([str(tmp_path / "empty")])
