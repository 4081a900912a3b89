"""Solved results on disk: one ``<name>.npz`` per result, a JSON document beside numpy
arrays, written atomically (:func:`skwrinkle.io.atomic_write`).

Every cache of solved cases goes through :class:`Cache`: the global/local cases of
:mod:`skwrinkle.studies.cases` (``case-<key>-code-<code>.npz``, the document under
``summary``) and the global/local against conventional pairs of
:mod:`skwrinkle.studies.pairs` (``<kind>_d<density>_<hash>-code-<code>.npz``, the
document under ``numbers``). Each names its files from a hash of the settings its
result depends on and from :func:`code_hash`, the hash of the code that computes it, so
a cached result is read back instead of solved again, and never after the numerics
changed. :func:`cache_entries` lists a cache folder, :func:`clear_cache` empties it of
what this code would no longer read back.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import re
import warnings
import zipfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import numpy as np

from ..io import atomic_write

DEFAULT_CACHE = Path(os.environ.get("SKWRINKLE_CACHE", Path.home() / ".cache" / "skwrinkle"))

#: the modules of the package (paths relative to it) left out of :func:`code_hash`:
#: those that only parse a command line, draw, re-export, or name, store and list
#: cached files, so that a change of them cannot change a number of a result
NOT_NUMERICS = ("cli.py", "preflight.py", "reproduce.py", "assignments.py", "plotting.py",
                "studies/__init__.py", "studies/cache.py")
#: the distributions whose versions :func:`code_hash` includes: the arithmetic of a
#: result is theirs too (the linear solver is left out, as it is of the case keys)
NUMERIC_DEPENDENCIES = ("numpy", "scipy", "scikit-fem")
PACKAGE = Path(__file__).resolve().parent.parent
CODE_PART = "-code-"
CHECKPOINT_SUFFIX = ".checkpoint"
#: the names, before their code part, of the cached results of each kind, and the entry
#: of their file that holds the JSON document
NAMES = {"case": (re.compile(r"case-[0-9a-f]{16}(-stabilisation-[0-9a-f]+)?"), "summary"),
         "pair": (re.compile(r"(local|conventional)_d[0-9]+_[0-9a-f]{12}"), "numbers")}
_CODE = re.compile(r"(?P<base>.+?)(?:" + CODE_PART + r"(?P<code>[0-9a-f]+))?")
UNREADABLE = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile)


def _plain(value):
    """numpy scalars and arrays as JSON values."""
    return value.item() if isinstance(value, np.generic) else np.asarray(value).tolist()


def _opened(path: Path):
    """``np.load`` of a cache file, refused in one line when it is not an ``.npz``
    archive (numpy would suggest ``allow_pickle``)."""
    if path.is_file() and not zipfile.is_zipfile(path):
        raise ValueError(f"cache file {path} is not an .npz archive (truncated, or another "
                         "kind of file)")
    return np.load(path, allow_pickle=False)


# ------------------------------------------------------------------ the code of a result

def numerics_files(root: Path = PACKAGE) -> list[str]:
    """The ``.py`` files under ``root`` that compute results, as paths relative to it
    (``/``-separated), sorted: every one but :data:`NOT_NUMERICS`."""
    root = Path(root)
    names = (p.relative_to(root).as_posix() for p in root.rglob("*.py"))
    return sorted(n for n in names if n not in NOT_NUMERICS and "__pycache__" not in n)


def source_hash(root: Path = PACKAGE) -> str:
    """A SHA-256 of :func:`numerics_files` under ``root``: each relative path and its
    contents (line ends made ``\\n``, so a checkout's line ends do not count), in the
    order of the paths."""
    digest = hashlib.sha256()
    for name in numerics_files(root):
        data = (Path(root) / name).read_bytes().replace(b"\r\n", b"\n")
        digest.update(f"{name}\0{len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()


def _version(distribution: str) -> str:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "unknown"


@functools.lru_cache(maxsize=None)
def code_hash() -> str:
    """12 hex digits naming the code that computes a result, the part of every cache
    name that makes a result of other code stale.

    The rule: :func:`source_hash` of this package's ``.py`` files, every one but
    :data:`NOT_NUMERICS` (``cli.py``, ``plotting.py``, ``studies/__init__.py`` and this
    module: they parse a command line, draw, re-export, or name, store and list cache
    files, so no number of a result depends on them; a change of the cache's file layout
    must change the names itself), and the versions of :data:`NUMERIC_DEPENDENCIES`.
    A whitespace change of a numerics file counts too (no file is parsed). The scripts
    outside the package (figures, benchmarks) and the linear solver do not count.

    Computed once per process, at the first call (a worker process computes its own,
    from the code it imported); the same in every process for the same files."""
    versions = {name: _version(name) for name in NUMERIC_DEPENDENCIES}
    text = json.dumps({"source": source_hash(), "versions": versions}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def with_code(name: str) -> str:
    """``<name>-code-<code_hash()>``: the file name of a result of this code."""
    return f"{name}{CODE_PART}{code_hash()}"


# ------------------------------------------------------------------ a folder of results

def cache_folder(folder, *, writing: bool = False) -> Path:
    """``folder`` as a Path, refused when it cannot hold a cache: not a path, a file,
    or (``writing``) a folder that cannot be created or written to."""
    if not isinstance(folder, (str, os.PathLike)):
        raise TypeError(f"cache = {folder!r} is not allowed: the path of a folder")
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"cache = {str(folder)!r} is a file, not a folder")
    if writing:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ValueError(f"cache = {str(folder)!r}: cannot create the folder ({err})") from None
        if not os.access(folder, os.W_OK | os.X_OK):
            raise ValueError(f"cache = {str(folder)!r}: the folder is not writable")
    return folder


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
        with _opened(self.path(name)) as data:
            return (json.loads(str(data[self.document])),
                    {k: data[k] for k in data.files if k != self.document})

    def read(self, name: str) -> tuple[dict, dict] | None:
        """(document, arrays) of the result ``name``, or None when it is not cached. A
        file that cannot be read (truncated, not a cache file) counts as not cached,
        with a RuntimeWarning naming it: the case is solved again and the file replaced."""
        if name not in self:
            return None
        try:
            return self.load(name)
        except UNREADABLE as err:
            warnings.warn(f"cache file {self.path(name)} cannot be read "
                          f"({type(err).__name__}: {err}): solving its case again",
                          RuntimeWarning, stacklevel=3)
            return None


# ------------------------------------------------------------------ listing and clearing

@dataclass(frozen=True)
class CacheEntry:
    """One file of a cache folder (see :func:`cache_entries`)."""

    name: str                   # the file name without .npz
    kind: str                   # "case", "local", "conventional" or "checkpoint"
    path: Path
    size: int                   # bytes
    modified: float             # modification time, seconds since the epoch
    code: str | None            # the code hash in the name; None: named before it was
    current: bool               # read back by this code (its code hash, and readable)
    description: str | None     # the settings of the result, from its document
    heights_um: dict | None     # its maximum wrinkle heights [µm]: "region", "AA"
    error: str | None = None    # why its document cannot be read


def _kind(base: str) -> str | None:
    """The kind of a cached result from its name without the code part (None: not a
    name of a cache of skwrinkle)."""
    if base.endswith(CHECKPOINT_SUFFIX):
        return "checkpoint" if _kind(base[:-len(CHECKPOINT_SUFFIX)]) else None
    if NAMES["case"][0].fullmatch(base):
        return "case"
    if NAMES["pair"][0].fullmatch(base):
        return base.split("_", 1)[0]
    return None


def _described(document: dict, kind: str) -> tuple[str, dict]:
    """A line of the settings and the heights of a result from its JSON document."""
    if kind == "case" and "case_file" in document:
        changes = ", ".join(f"{k} = {v}" for k, v in document.get("sweep_changes", {}).items())
        return f"sweep of {document['case_file']['path']}: {changes}", None
    if kind == "case":
        p, options = document["parameters"], document["local_options"]
        heights = {"region": document["max_wrinkle_height_um"],
                   "AA": document["local"]["max_wrinkle_height_AA_um"]}
    else:
        settings = document["settings"]
        p, options = settings["problem"], settings
        heights = {"AA": document["aa_metrics"]["max_height_um"]}
    return (f"t = {1e3 * p['thickness']:g} µm, T1 = {p['T1']:g} N, T2 = {p['T2']:g} N, "
            f"density {options['density']}, {options['lbc']}"), heights


def _entry(path: Path) -> CacheEntry | None:
    name = path.name[:-len(".npz")]
    parts = _CODE.fullmatch(name.removesuffix(CHECKPOINT_SUFFIX))
    base = parts["base"] + (CHECKPOINT_SUFFIX if name.endswith(CHECKPOINT_SUFFIX) else "")
    kind = _kind(base)
    if kind is None:
        return None
    stat = path.stat()
    description = heights = error = None
    if kind != "checkpoint":
        entry = NAMES["case" if kind == "case" else "pair"][1]
        try:
            with _opened(path) as data:
                document = json.loads(str(data[entry]))
        except UNREADABLE as err:
            error = f"{type(err).__name__}: {err}"
        else:
            try:
                description, heights = _described(document, kind)
            except (KeyError, TypeError):    # a document of an older layout: still current
                pass
    return CacheEntry(name, kind, path, stat.st_size, stat.st_mtime, parts["code"],
                      parts["code"] == code_hash() and error is None, description, heights,
                      error)


def cache_entries(folder=DEFAULT_CACHE) -> list[CacheEntry]:
    """Every cached result and checkpoint in the cache folder ``folder``, sorted by name.

    Returns
    -------
    list of CacheEntry
        For each file named as a cache of skwrinkle names its results (other files are
        left out): its ``name`` (without ``.npz``), ``kind`` ("case": a global/local
        case of :mod:`~skwrinkle.studies.cases`; "local" or "conventional": a case of
        :mod:`~skwrinkle.studies.pairs`; "checkpoint": the load stepping of a pair case
        as it went), ``path``, ``size`` [bytes], ``modified`` [seconds since the
        epoch], ``code`` (the code hash in its name, None for a name without one: made
        before the names had it), ``current`` (True when this code reads it back: its
        code is :func:`code_hash` and it can be read), and for a result its
        ``description`` (thickness, loads, density, LBC), ``heights_um`` (the maximum
        wrinkle height over the local region, "region", and along AA', "AA") or, when
        its document cannot be read, ``error``.
    """
    folder = cache_folder(folder)
    if not folder.is_dir():
        raise ValueError(f"cache = {str(folder)!r}: the folder does not exist")
    entries = (_entry(path) for path in folder.glob("*.npz"))
    return sorted((entry for entry in entries if entry is not None), key=lambda e: e.name)


def clear_cache(folder=DEFAULT_CACHE, stale_only: bool = True) -> int:
    """Remove the entries of :func:`cache_entries` from the cache folder ``folder``: with
    ``stale_only`` those that are not ``current`` (computed by other code, named before
    the code hash, or unreadable), else every one. Files not named as cached results are
    never removed.

    Returns
    -------
    int
        The number of files removed.
    """
    if not isinstance(stale_only, bool):
        raise TypeError(f"stale_only = {stale_only!r} is not allowed: True or False")
    removed = 0
    for entry in cache_entries(folder):
        if not (stale_only and entry.current):
            entry.path.unlink(missing_ok=True)
            removed += 1
    return removed
