"""What the skwrinkle command and the checkpoints refuse, and how: one clear line naming
the option, file or setting, before any solve (every CLI row fails if a solve starts).

``REFUSALS`` is the table of README's Reliability section; each row runs in a fresh
temporary working folder (also when ``python tests/refusals.py`` prints the table)."""
import contextlib
import io
import json
import os
import tempfile
from unittest import mock

import numpy as np
import pytest
import scipy.sparse as sp

from refusals import Refusal
from skwrinkle.cli import conventional_metadata, local_metadata, main
from skwrinkle.globallocal import LocalOptions
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.solvers import System, load_stepping
from skwrinkle.solvers.checkpoint import CheckpointError, RunState, save_checkpoint


class CLIError(Exception):
    """The command stopped: its exit status and the last line it wrote to stderr."""


#: what a refused command must never reach
SOLVES = ("skwrinkle.problems.corner.solve_global", "skwrinkle.globallocal.local_model",
          "skwrinkle.globallocal.solve_local", "skwrinkle.globallocal.conventional_model",
          "skwrinkle.globallocal.solve_conventional")


def _solve_started(*args, **kwargs):
    raise AssertionError("a solve started before the input was refused")


def in_scratch(call):
    """``call`` run in a fresh temporary working folder, where the files it is given
    and writes live."""
    def run():
        previous = os.getcwd()
        with tempfile.TemporaryDirectory(prefix="skwrinkle-refusals-") as scratch:
            os.chdir(scratch)
            try:
                return call()
            finally:
                os.chdir(previous)
    return run


def cli(*argv, before=(), solve=False, patches=()):
    """``skwrinkle argv`` as a call that raises CLIError('exit N: <last stderr line>');
    ``before``: functions run first (they write the files the command is given);
    unless ``solve``, any solve fails the test."""
    def call():
        for prepare in before:
            prepare()
        err = io.StringIO()
        with contextlib.ExitStack() as stack:
            for target in () if solve else SOLVES:
                stack.enter_context(mock.patch(target, _solve_started))
            for target, value in patches:
                stack.enter_context(mock.patch(target, value))
            stack.enter_context(contextlib.redirect_stderr(err))
            stack.enter_context(contextlib.redirect_stdout(io.StringIO()))
            try:
                main(list(argv))
            except SystemExit as stop:
                lines = err.getvalue().strip().splitlines()
                raise CLIError(f"exit {stop.code}: {lines[-1] if lines else ''}") from None
        raise AssertionError(f"skwrinkle {' '.join(argv)} was not refused")
    return in_scratch(call)


def tiny_system(fixed=(0,), load=1.0):
    """Two unit springs, loaded at dof 1."""
    return System(2, lambda x: (np.asarray(x, dtype=float), sp.identity(2, format="csr")),
                  np.array([0.0, load]), fixed=list(fixed))


def checkpoint(name, metadata=None):
    """Write the checkpoint ``name`` of a tiny run described by ``metadata``."""
    def write():
        save_checkpoint(name, RunState(np.zeros(2), np.zeros(2), 0.0, 0.1), tiny_system(), {},
                        metadata or {}, None)
    return write


def written_run(name, metadata=None, **stepping):
    """Run the tiny system to the end with the checkpoint ``name``."""
    def write():
        load_stepping(tiny_system(), checkpoint=name, metadata=metadata, **stepping)
    return write


def file(name, content: bytes = b""):
    def write():
        with open(name, "wb") as fh:
            fh.write(content)
    return write


def folder(name):
    def make():
        import os
        os.makedirs(name, exist_ok=True)
    return make


def damaged(name, how):
    """A real checkpoint ``name`` damaged: 'truncated' (its first half) or 'corrupted'
    (bytes in its middle changed)."""
    def write():
        checkpoint(name, local_metadata(CornerMembrane(), LocalOptions()))()
        data = bytearray(open(name, "rb").read())
        if how == "truncated":
            data = data[:len(data) // 2]
        else:
            middle = len(data) // 2
            data[middle:middle + 64] = b"\xff" * 64
        open(name, "wb").write(bytes(data))
    return write


def foreign_checkpoint(name):
    def write():
        np.savez(name, meta=np.array(json.dumps({"format": 99})), x=np.zeros(2))
    return write


def pickled(name):
    def write():
        np.savez(name, meta=np.array([{"format": 1}], dtype=object))
    return write


def npy(name):
    def write():
        with open(name, "wb") as fh:
            np.save(fh, np.zeros(3))
    return write


LBC1 = local_metadata(CornerMembrane(), LocalOptions(lbc="LBC1"))
CONVENTIONAL = conventional_metadata(CornerMembrane(density=1), 1, 1e-4, 0, "uniform")
RESUME = ("--out", "out", "--checkpoint", "run.npz", "--resume")
LOCAL_RESUME = ("local",) + RESUME
TOO_LARGE = r"exit 2: .*--density 1000: the {} model would have .*about .* unknowns, .* GiB .*: " \
            r"choose --density \d+ or less \(or --force"


REFUSALS = [
    # ------------------------------------------------------------ CLI options
    Refusal("CLI options", "--seed -1", cli("local", "--seed", "-1"), CLIError,
            r"exit 2: .*argument --seed: '-1' is not allowed: an integer >= 0"),
    Refusal("CLI options", "--seed 1.5", cli("conventional", "--seed", "1.5"), CLIError,
            r"exit 2: .*argument --seed: '1.5' is not allowed: an integer >= 0"),
    Refusal("CLI options", "--imperfection -1e-4 (a negative number in exponent form)",
            cli("local", "--imperfection", "-1e-4"), CLIError,
            r"exit 2: .*argument --imperfection: '-1e-4' is not allowed: a fraction of the "
            r"thickness, >= 0"),
    Refusal("CLI options", "--imperfection nan (conventional)",
            cli("conventional", "--imperfection", "nan"), CLIError,
            r"exit 2: .*argument --imperfection: 'nan' is not allowed"),
    Refusal("CLI options", "--T1 -1e-3 (parsed, then refused by CornerMembrane)",
            cli("global", "--T1", "-1e-3"), CLIError,
            r"exit 2: skwrinkle global: error: T1 = -0.001 is not allowed: a corner load in N"),
    Refusal("CLI options", "--size -3", cli("local", "--size", "-3"), CLIError,
            r"exit 2: .*argument --size: '-3' is not allowed: a length in mm, > 0"),
    Refusal("CLI options", "--margin -5", cli("local", "--margin", "-5"), CLIError,
            r"exit 2: .*margin = -5.0 is not allowed: a length in mm, >= 0"),
    Refusal("CLI options", "--density 0", cli("local", "--density", "0"), CLIError,
            r"exit 2: .*density = 0 is not allowed: a positive integer"),
    Refusal("CLI options", "--corner 7", cli("local", "--corner", "7"), CLIError,
            r"exit 2: .*corner must be one of \(1, 2, 3, 4\)"),
    Refusal("CLI options", "--solver bogus", cli("local", "--solver", "bogus"), CLIError,
            r"exit 2: skwrinkle local: error: --solver bogus: linear solver 'bogus' is not "
            r"known: choose one of"),
    Refusal("CLI options", "--solver bogus (conventional)",
            cli("conventional", "--solver", "bogus"), CLIError, r"exit 2: .*--solver bogus"),
    Refusal("CLI options", "--density 1000 (global)", cli("global", "--density", "1000"),
            CLIError, TOO_LARGE.format("global")),
    Refusal("CLI options", "--density 1000 (local)", cli("local", "--density", "1000"),
            CLIError, TOO_LARGE.format("local")),
    Refusal("CLI options", "--density 1000 (conventional)",
            cli("conventional", "--density", "1000"), CLIError, TOO_LARGE.format("conventional")),
    Refusal("CLI options", "reproduce fig99", cli("reproduce", "fig99"), CLIError,
            r"exit 2: .*unknown figure \['fig99'\]: choose from"),
    Refusal("CLI options", "reproduce --out DIR --in-place",
            cli("reproduce", "table1", "--out", "x", "--in-place"), CLIError,
            r"exit 2: .*--out and --in-place exclude each other"),
    # ------------------------------------------------------------ Output folder
    Refusal("Output folder", "--out that is a file",
            cli("global", "--out", "a_file", before=[file("a_file")]), CLIError,
            r"exit 2: skwrinkle global: error: --out a_file is a file, not a folder"),
    Refusal("Output folder", "--out inside a file",
            cli("local", "--out", "a_file/sub", before=[file("a_file")]), CLIError,
            r"exit 2: .*--out a_file/sub cannot be a folder: a_file is a file"),
    Refusal("Output folder", "--out that is not writable",
            cli("conventional", "--out", "out", patches=[("os.access", lambda *a, **k: False)]),
            CLIError, r"exit 2: .*--out out cannot be made: \. is not writable"),
    Refusal("Output folder", "reproduce --out that is a file",
            cli("reproduce", "table1", "--out", "a_file", before=[file("a_file")]), CLIError,
            r"exit 2: .*--out a_file is a file, not a folder"),
    # ------------------------------------------------------------ Checkpoints
    Refusal("Checkpoints", "--checkpoint missing.npz --resume",
            cli("local", "--checkpoint", "missing.npz", "--resume"), CLIError,
            r"exit 2: .*checkpoint missing.npz does not exist"),
    Refusal("Checkpoints", "an empty checkpoint", cli(*LOCAL_RESUME, before=[file("run.npz")]),
            CLIError, r"exit 2: .*checkpoint run.npz is empty: give a checkpoint that skwrinkle "
            r"wrote"),
    Refusal("Checkpoints", "a truncated checkpoint",
            cli(*LOCAL_RESUME, before=[damaged("run.npz", "truncated")]), CLIError,
            r"exit 2: .*checkpoint run.npz cannot be read as .npz"),
    Refusal("Checkpoints", "a corrupted checkpoint",
            cli(*LOCAL_RESUME, before=[damaged("run.npz", "corrupted")]), CLIError,
            r"exit 2: .*checkpoint run.npz (is truncated or corrupted|cannot be read as .npz)"),
    Refusal("Checkpoints", "an .npz that is not a checkpoint",
            cli(*LOCAL_RESUME, before=[lambda: np.savez("run.npz", a=np.arange(3))]), CLIError,
            r"exit 2: .*checkpoint run.npz is an .npz archive without the checkpoint's 'meta'"),
    Refusal("Checkpoints", "a checkpoint of another format",
            cli(*LOCAL_RESUME, before=[foreign_checkpoint("run.npz")]), CLIError,
            r"exit 2: .*checkpoint run.npz is not a skwrinkle checkpoint of format 1"),
    Refusal("Checkpoints", "pickled objects (never loaded)",
            cli(*LOCAL_RESUME, before=[pickled("run.npz")]), CLIError,
            r"exit 2: .*checkpoint run.npz holds pickled Python objects, which a checkpoint "
            r"never does"),
    Refusal("Checkpoints", "a single array (.npy)", cli(*LOCAL_RESUME, before=[npy("run.npz")]),
            CLIError, r"exit 2: .*checkpoint run.npz is a single array \(.npy\)"),
    Refusal("Checkpoints", "a folder as the checkpoint to resume",
            cli(*LOCAL_RESUME, before=[folder("run.npz")]), CLIError,
            r"exit 2: .*checkpoint run.npz is a folder, not a file"),
    Refusal("Checkpoints", "a folder as the checkpoint to write",
            cli("local", "--checkpoint", "run.npz", before=[folder("run.npz")]), CLIError,
            r"exit 2: .*--checkpoint run.npz is a folder, not a file"),
    Refusal("Checkpoints", "an existing checkpoint without --resume (it would be lost)",
            cli("conventional", "--checkpoint", "run.npz", before=[checkpoint("run.npz")]),
            CLIError, r"exit 2: .*--checkpoint run.npz exists: add --resume to go on from it"),
    Refusal("Checkpoints", "a checkpoint inside a file",
            cli("local", "--checkpoint", "a_file/run.npz", before=[file("a_file")]), CLIError,
            r"exit 2: .*--checkpoint a_file/run.npz: a_file is a file, not a folder"),
    Refusal("Checkpoints", "read_checkpoint of a missing file",
            in_scratch(lambda: load_stepping(tiny_system(), resume="missing.npz")), CheckpointError,
            r"^checkpoint missing.npz does not exist$"),
    # ------------------------------------------------------------ Resume
    Refusal("Resume", "--resume without --checkpoint", cli("local", "--resume"), CLIError,
            r"exit 2: .*--resume needs --checkpoint FILE"),
    Refusal("Resume", "an LBC1 checkpoint resumed with --lbc LBC3",
            cli(*LOCAL_RESUME, "--lbc", "LBC3", before=[checkpoint("run.npz", LBC1)]), CLIError,
            r"exit 2: .*cannot resume from checkpoint run.npz: it was written with local.lbc = "
            r"'LBC1'; this run has local.lbc = 'LBC3'$"),
    Refusal("Resume", "a seed-0 checkpoint resumed with --seed 5",
            cli(*LOCAL_RESUME, "--seed", "5", before=[checkpoint("run.npz", LBC1)]), CLIError,
            r"exit 2: .*it was written with local.seed = 0; this run has local.seed = 5$"),
    Refusal("Resume", "two differences at once, all named",
            cli(*LOCAL_RESUME, "--seed", "5", "--T1", "20",
                before=[checkpoint("run.npz", LBC1)]), CLIError,
            r"written with problem.T1 = 22.5, local.seed = 0; this run has problem.T1 = 20.0, "
            r"local.seed = 5$"),
    Refusal("Resume", "a conventional checkpoint resumed by local",
            cli(*LOCAL_RESUME, before=[checkpoint("run.npz", CONVENTIONAL)]), CLIError,
            r"exit 2: .*written with command = 'conventional', no local; this run has "
            r"command = 'local', local = \{\.\.\.\}$"),
    Refusal("Resume", "a checkpoint that records no model resumed by the CLI",
            cli(*LOCAL_RESUME, before=[checkpoint("run.npz")]), CLIError,
            r"exit 2: .*checkpoint run.npz: it records no metadata of the model it was written "
            r"for, so it cannot be checked against this run's \(command, problem, local\); "
            r"start anew$"),
    Refusal("Resume", "a conventional checkpoint resumed with --seed 5",
            cli("conventional", *RESUME, "--seed", "5",
                before=[checkpoint("run.npz", CONVENTIONAL)]), CLIError,
            r"written with conventional.seed = 0; this run has conventional.seed = 5$"),
    Refusal("Resume", "load_stepping resumed with other metadata",
            in_scratch(lambda: (written_run("run.npz", {"lbc": "LBC1"})(),
                     load_stepping(tiny_system(), resume="run.npz", metadata={"lbc": "LBC3"}))),
            CheckpointError, r"written with lbc = 'LBC1'; this run has lbc = 'LBC3'$"),
    Refusal("Resume", "load_stepping resumed with another increment",
            in_scratch(lambda: (written_run("run.npz", increment=0.25)(),
                     load_stepping(tiny_system(), resume="run.npz", increment=0.5))),
            CheckpointError, r"written with increment = 0.25; this run has increment = 0.5$"),
    Refusal("Resume", "load_stepping resumed on a system with other supports",
            in_scratch(lambda: (written_run("run.npz")(),
                     load_stepping(tiny_system(fixed=[1]), resume="run.npz"))),
            CheckpointError, r"written for a system with other fixed dofs \(supports or "
            r"boundary conditions\)"),
    Refusal("Resume", "load_stepping resumed on a system with other loads",
            in_scratch(lambda: (written_run("run.npz")(),
                     load_stepping(tiny_system(load=2.0), resume="run.npz"))),
            CheckpointError, r"written for a system with other loads \(norm 1, this system's 2\)"),
    Refusal("Resume", "load_stepping resumed on a system with other unknowns",
            in_scratch(lambda: (written_run("run.npz")(),
                     load_stepping(System(3, lambda x: (x, sp.identity(3, format="csr")),
                                          np.ones(3)), resume="run.npz"))),
            CheckpointError, r"checkpoint run.npz has 2 dofs, the system 3"),
    # ------------------------------------------------------------ Solves
    Refusal("Solves", "a global solve that does not converge (t = 1e-12 mm, T1 = 0)",
            cli("global", "--thickness", "1e-12", "--T1", "0", "--quiet", "--out", "out",
                solve=True), CLIError,
            r"exit 1: skwrinkle global: error: the solve did not converge: load stepping "
            r"stopped at load factor 0"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=lambda row: f"{row.category}: {row.what}")
def test_refused(row):
    with pytest.raises(row.error, match=row.match):
        row.call()
