"""multilift.counts: a count and its noun agree in number."""

from multilift.counts import counted


def test_one_is_singular_and_every_other_count_plural():
    assert counted(1, "seed") == "1 seed"
    assert counted(3, "seed") == "3 seeds"
    assert counted(0, "seed") == "0 seeds"
    assert counted(2, "cell") == "2 cells"
