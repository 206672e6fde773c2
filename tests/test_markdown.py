"""multilift.markdown: the one table writer (pandas' to_markdown), checked against tables
written out by hand."""

import pandas as pd
import pytest

from multilift.markdown import cells, frame_table, table, unpadded


def test_table_pads_columns_and_keeps_cells_as_written():
    text = table(["cell", "error"], [["a", "0.150"], ["long name", "—"]])
    assert text == ("| cell      | error   |\n"
                    "|-----------|---------|\n"
                    "| a         | 0.150   |\n"
                    "| long name | —       |\n")


def test_a_pipe_inside_a_cell_is_escaped_so_the_row_keeps_its_columns():
    text = table(["claim", "n"], [["|e| falls", "3"]])
    row = text.splitlines()[2]
    assert row == "| \\|e\\| falls | 3   |"
    assert len(row.replace("\\|", "").split("|")) == 4  # two cells between three bars


def test_no_rows_gives_the_header_alone():
    assert table(["a", "b"], []) == "| a   | b   |\n|-----|-----|\n"


def test_a_row_of_the_wrong_length_is_refused_by_count():
    with pytest.raises(ValueError, match=r"every row needs 2 cells .*got \[1\]"):
        table(["a", "b"], [["only one"]])


def test_frame_table_formats_floats_only():
    frame = pd.DataFrame({"N": [3, 6], "ms": [0.14159, 2.5], "name": ["x", "y"]})
    assert frame_table(frame, ".3f") == ("| N   | ms    | name   |\n"
                                         "|-----|-------|--------|\n"
                                         "| 3   | 0.142 | x      |\n"
                                         "| 6   | 2.500 | y      |\n")


def test_unpadded_rewrites_rows_only_and_keeps_escaped_bars():
    text = "# title\n\n" + table(["claim", "n"], [["|e| falls", "3"], ["x", "10"]]) + "after |\n"
    assert unpadded(text) == ("# title\n\n| claim | n |\n|-------------|-----|\n"
                              "| \\|e\\| falls | 3 |\n| x | 10 |\nafter |\n")
    assert cells(table(["a", "b"], [["p|q", "r"]]).splitlines()[2]) == ["p\\|q", "r"]
