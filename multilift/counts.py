"""A count and its noun in agreement, as every table, figure and log line writes it: `1 seed`,
`3 seeds`, `0 seeds`. Importing it imports nothing (the training path's log lines use it)."""


def counted(count: int, noun: str) -> str:
    """`count` and `noun`, the noun plural (an `s` added) unless the count is exactly 1."""
    return f"{count} {noun}" + ("" if count == 1 else "s")
