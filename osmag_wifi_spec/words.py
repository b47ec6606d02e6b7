"""Words for counts, as every message of the package writes them."""

from __future__ import annotations


def plural(n: int, word: str, *, grouped: bool = True) -> str:
    """``n`` and ``word``, with an s unless n is 1; thousands grouped with commas unless ``grouped=False``.

    >>> plural(1, "level"), plural(3, "level"), plural(1500, "fingerprint")
    ('1 level', '3 levels', '1,500 fingerprints')
    >>> plural(1500, "error", grouped=False)
    '1500 errors'
    """
    return (f"{n:,}" if grouped else str(n)) + " " + plural_word(n, word)


def plural_word(n: int, word: str) -> str:
    """``word`` for ``n`` of it: with an s unless n is 1.

    >>> plural_word(1, "row"), plural_word(2, "row")
    ('row', 'rows')
    """
    return word if n == 1 else word + "s"
