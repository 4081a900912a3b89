"""Old spellings kept working: keyword arguments renamed in the 0.2 layout."""
from __future__ import annotations

import warnings


def renamed_keyword(new_value, old_value, *, new: str, old: str, where: str):
    """The value of a renamed keyword: ``new_value`` unless the caller used the old name.

    Passing both is an error; the old name alone works with a ``DeprecationWarning``.
    None means "not given".
    """
    if old_value is None:
        return new_value
    if new_value is not None:
        raise TypeError(f"{where}() got both {new!r} and its old name {old!r}: pass {new!r} only")
    warnings.warn(f"{where}(): {old!r} is now called {new!r}", DeprecationWarning, stacklevel=3)
    return old_value
