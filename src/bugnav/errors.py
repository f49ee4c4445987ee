"""Errors a user can act on. Each message is one line naming the file, the item and the reason."""


class BugnavError(Exception):
    """Base class for bugnav's user-facing errors (the CLI prints the message and exits 2)."""


class SceneError(BugnavError, ValueError):
    """A scene (file or object) is invalid. ``str(err)`` is the one-line message."""


def did_you_mean(word: object, choices, cutoff: float = 0.6) -> str:
    """``" (did you mean 'x'?)"`` for the choice closest to ``word``, or ``""`` when none is close.

    >>> did_you_mean("centre", ["center", "radius"])
    " (did you mean 'center'?)"
    >>> did_you_mean("tangent_bug", ["bug1", "tangentbug"])
    " (did you mean 'tangentbug'?)"
    >>> did_you_mean("xyz", ["center", "radius"])
    ''
    >>> did_you_mean("x", [])
    ''
    >>> did_you_mean("bug3", ["bug1", "bug2", "mbug"])  # a tie: the longest common start, then the first
    " (did you mean 'bug1'?)"
    """
    import difflib
    import os

    if not isinstance(word, str):
        return ""
    if isinstance(choices, (set, frozenset)):
        choices = sorted(choices, key=str)
    names = [str(c) for c in choices]
    lowered = {n.lower(): n for n in names}
    close = difflib.get_close_matches(word.lower(), list(lowered), n=max(1, len(lowered)), cutoff=cutoff)
    if close:  # ties went to the last in alphabetical order ('bug3' -> 'mbug')

        def score(c: str) -> float:
            return difflib.SequenceMatcher(None, word.lower(), c).ratio()

        best = score(close[0])
        tied = [c for c in lowered if c in close and score(c) == best]
        close = [max(tied, key=lambda c: len(os.path.commonprefix([word.lower(), c])))]
    if not close:  # 'tangent_bug' / 'tangent-bug' for 'tangentbug'
        bare = {n.lower().replace("_", "").replace("-", ""): n for n in names}
        hit = bare.get(word.lower().replace("_", "").replace("-", ""))
        return f" (did you mean {hit!r}?)" if hit else ""
    return f" (did you mean {lowered[close[0]]!r}?)"
