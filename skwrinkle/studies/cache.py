"""Solved results on disk: one ``<name>.npz`` per result, a JSON document beside numpy
arrays, written atomically (:func:`skwrinkle.io.atomic_write`).

Every cache of solved cases goes through :class:`Cache`: the global/local cases of
:mod:`skwrinkle.studies.cases` (``case-<key>.npz``, the document under ``summary``) and
the global/local against conventional pairs of :mod:`skwrinkle.studies.pairs`
(``<kind>_d<density>_<hash>.npz``, the document under ``numbers``). Each names its
files from a hash of what its result depends on, so a cached result is read back
instead of solved again.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io import atomic_write


def _plain(value):
    """numpy scalars and arrays as JSON values."""
    return value.item() if isinstance(value, np.generic) else np.asarray(value).tolist()


class Cache:
    """A folder of solved results.

    Parameters
    ----------
    folder : path
        Where the ``<name>.npz`` files are (created on the first save).
    document : str
        The entry of each file that holds its JSON document.
    """

    def __init__(self, folder, document: str = "summary"):
        self.folder = Path(folder)
        self.document = document

    def __repr__(self):
        return f"Cache({str(self.folder)!r}, document={self.document!r})"

    def path(self, name: str) -> Path:
        """The file of the result ``name``."""
        return self.folder / f"{name}.npz"

    def __contains__(self, name: str) -> bool:
        return self.path(name).exists()

    def names(self) -> list[str]:
        """The names of the results in the cache, sorted (checkpoints left out)."""
        return sorted(p.stem for p in self.folder.glob("*.npz")
                      if not p.name.endswith(".checkpoint.npz"))

    def save(self, name: str, document: dict, arrays: dict) -> Path:
        """Store ``document`` (JSON; numpy values allowed) and ``arrays`` as ``name``."""
        path = self.path(name)
        text = json.dumps(document, default=_plain)
        with atomic_write(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(fh, **{self.document: np.array(text)}, **arrays)
        return path

    def load(self, name: str) -> tuple[dict, dict]:
        """(document, arrays) of the result ``name``."""
        with np.load(self.path(name), allow_pickle=False) as data:
            return (json.loads(str(data[self.document])),
                    {k: data[k] for k in data.files if k != self.document})
