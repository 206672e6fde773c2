"""multilift.report.titles: a title wrapped to its figure's width, each line and word kept."""

from multilift.report.titles import fitted


def test_a_title_wraps_at_spaces_to_the_width_of_its_figure():
    # 2 in at 9 pt: 144 pt / (0.55 x 9 pt) = 29 characters a line.
    title = "alpha beta gamma delta epsilon zeta eta theta\nsecond line"
    assert fitted(title, 2.0) == "alpha beta gamma delta\nepsilon zeta eta theta\nsecond line"


def test_a_word_longer_than_a_line_stays_whole():
    command = "python -m multilift.run +ablation=history hydra.sweep.dir=runs/ablations/history"
    lines = fitted(command, 2.0).splitlines()
    assert "hydra.sweep.dir=runs/ablations/history" in lines
    assert " ".join(lines) == command


def test_a_short_title_is_left_as_it_is():
    assert fitted("history ablation — GPU: X", 8.0) == "history ablation — GPU: X"
