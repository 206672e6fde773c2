"""Cell states from the files a cell leaves (synthetic folders)."""

from multilift.pipeline import layout
from tests.report.synthetic import PRESET, make_cell, run


def test_cell_states_follow_the_files(tmp_path):
    done = make_cell(tmp_path, "critic", "local", 0, {"setpoint": [run(0.1, 5.0)]})
    assert layout.cell_state(done, PRESET, ["setpoint"]) == layout.DONE
    assert layout.cell_state(done, PRESET, ["setpoint", "hover"]) == layout.TRAINED
    assert layout.missing_scenarios(done, PRESET, ["hover", "setpoint"]) == ["hover"]
    copied = make_cell(tmp_path / "reports", "critic", "local", 0)
    (copied / layout.POLICY_DIR).rmdir()  # reports/ keeps no weights: evaluation cannot run
    assert layout.cell_state(copied, PRESET, ["setpoint"]) == layout.INTERRUPTED
    assert layout.cell_state(copied, PRESET, []) == layout.DONE
    (done / layout.SUMMARY_FILE).unlink()  # killed before training finished
    assert layout.cell_state(done, PRESET, ["setpoint"]) == layout.INTERRUPTED
    (done / layout.CONFIG_FILE).unlink()
    assert layout.cell_state(done, PRESET, ["setpoint"]) == layout.NEW
    failed = make_cell(tmp_path, "critic", "centralized", 0, {"setpoint": []}, error="boom")
    assert layout.cell_state(failed, PRESET, ["setpoint"]) == layout.FAILED
    assert layout.find_cells(tmp_path) == sorted([done, failed])
    assert layout.find_cells(done) == [done]
