"""Figure titles that fit their figure: matplotlib wraps no suptitle, so a long one runs off."""

from matplotlib.font_manager import FontProperties
from matplotlib.textpath import TextToPath

MARGIN = 0.04  # fraction of the figure's width kept free of title text
_MEASURE = TextToPath()


def width_pt(text: str, points: float) -> float:
    """Width in points of `text` set in matplotlib's default font at `points`."""
    width, _, _ = _MEASURE.get_text_width_height_descent(text, FontProperties(size=points),
                                                         ismath=False)
    return width


def fitted(title: str, width_in: float, points: float = 9.0) -> str:
    """`title` wrapped at spaces so that each line, as measured in matplotlib's default font
    at `points`, fits a figure `width_in` inches wide less MARGIN; each of its lines starts a
    line of its own and no word is broken (a word wider than the figure keeps a line alone)."""
    room = width_in * 72 * (1 - MARGIN)
    out = []
    for line in title.splitlines():
        current = ""
        for word in line.split():
            candidate = f"{current} {word}" if current else word
            if current and width_pt(candidate, points) > room:
                out.append(current)
                current = word
            else:
                current = candidate
        out.append(current)
    return "\n".join(out)
