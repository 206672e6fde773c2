"""multilift.report.titles: a title wrapped to its figure's width, each line and word kept."""

import pytest

from multilift.report.titles import MARGIN, fitted, width_pt


def test_widths_are_measured_in_the_font_not_counted_in_characters():
    # DejaVu Sans: a capital M is about three times as wide as an i.
    assert width_pt("MMMMMMMMMM", 9.0) > 2.5 * width_pt("iiiiiiiiii", 9.0)
    assert width_pt("ab", 18.0) == pytest.approx(2 * width_pt("ab", 9.0))


def test_a_title_wraps_at_spaces_to_the_width_of_its_figure():
    title = "alpha beta gamma delta epsilon zeta eta theta\nsecond line"
    width_in = (width_pt("alpha beta gamma delta", 9.0) + 1) / 72 / (1 - MARGIN)
    lines = fitted(title, width_in).splitlines()
    assert lines[0] == "alpha beta gamma delta" and lines[-1] == "second line"
    assert all(width_pt(line, 9.0) <= width_in * 72 * (1 - MARGIN) for line in lines)
    assert " ".join(lines[:-1]) == title.splitlines()[0]


def test_capitals_wrap_sooner_than_lower_case():
    # One hardware line of the history bar chart ran off an 8-inch figure under a
    # characters-per-line estimate: every line must now fit.
    hardware = ("history ablation — trained on GPU: NVIDIA H100 80GB HBM3 x1 + GPU: NVIDIA H200 "
                "x1; evaluated on GPU: NVIDIA H100 80GB HBM3 x1 + GPU: NVIDIA H200 x1")
    lines = fitted(hardware, 8.0).splitlines()
    assert len(lines) >= 2
    assert all(width_pt(line, 9.0) <= 8.0 * 72 * (1 - MARGIN) for line in lines)


def test_a_word_longer_than_a_line_stays_whole():
    command = "python -m multilift.run +ablation=history hydra.sweep.dir=runs/ablations/history"
    lines = fitted(command, 2.0).splitlines()
    assert "hydra.sweep.dir=runs/ablations/history" in lines
    assert " ".join(lines) == command


def test_a_short_title_is_left_as_it_is():
    assert fitted("history ablation — GPU: X", 8.0) == "history ablation — GPU: X"
