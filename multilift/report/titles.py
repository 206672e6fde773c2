"""Figure titles that fit their figure (matplotlib wraps no suptitle; a long one runs off)."""

import textwrap


def fitted(title: str, width_in: float, points: float = 9.0) -> str:
    """`title` wrapped at spaces to a figure `width_in` inches wide: each of its lines on as
    many lines as characters of ~0.55 em at `points` need; no word is broken."""
    chars = max(20, int(width_in * 72 / (0.55 * points)))
    return "\n".join(textwrap.fill(line, chars, break_long_words=False)
                     for line in title.splitlines())
