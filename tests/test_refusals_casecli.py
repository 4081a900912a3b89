"""What `skwrinkle run` and `skwrinkle sweep` refuse, and how: one clear line naming the
case file's key or the option, before any solve and before any output folder is made."""
import os

import pytest

from refusals import Refusal
from test_refusals_cli import SOLVES, CLIError, cli, file

import skwrinkle.cli

CASES = "Case files on the command line"
#: a solve of a described problem or of a sweep's case must not start either
MORE_SOLVES = ("skwrinkle.problems.description_model.solve_description",
               "skwrinkle.studies.sweep.solve_sweep_case")
CORNER = '[problem]\nbuiltin = "corner"\n'
LOCAL = CORNER + '[analysis]\nstage = "local"\n'
RUN_COMMAND = skwrinkle.cli._run


def _solve_started(*args, **kwargs):
    raise AssertionError("a solve started before the input was refused")


def _run_then_no_folder(args):
    """The command's ``_run``, then the check that it made no output folder."""
    try:
        return RUN_COMMAND(args)
    finally:
        made = [name for name in ("out", "skwrinkle-out", "skwrinkle-sweep") if os.path.exists(name)]
        assert not made, f"{made} made before the input was refused"


def refused(*argv, case=None, before=(), patches=()):
    """``skwrinkle argv`` refused (``case``: the text of case.toml, written first), with
    no solve started and no output folder made."""
    before = tuple(before) + ((file("case.toml", case.encode()),) if case is not None else ())
    return cli(*argv, before=before, patches=(
        *patches, *((target, _solve_started) for target in MORE_SOLVES),
        ("skwrinkle.cli._run", _run_then_no_folder)))


RUN = ("run", "case.toml", "--out", "out")
SWEEP = ("sweep", "case.toml", "--out", "out", "--cache", "cache")

REFUSALS = [
    # ------------------------------------------------------------ skwrinkle run
    Refusal(CASES, "run of a case file that does not exist", refused("run", "nope.toml"),
            CLIError, r"exit 2: skwrinkle run: error: CASE.toml case file 'nope.toml' does "
                      r"not exist"),
    Refusal(CASES, "run of a file that is not TOML", refused(*RUN, case="[problem\n"),
            CLIError, r"exit 2: skwrinkle run: error: case.toml: not valid TOML"),
    Refusal(CASES, "run of a case with an unknown table", refused(*RUN, case=CORNER + "[mesh]\n"),
            CLIError, r"exit 2: .*case.toml: key 'mesh' is not known: allowed are \['analysis'"),
    Refusal(CASES, "run of a case with an unknown [local] key (the keys are LocalOptions' "
                   "fields)", refused(*RUN, case=LOCAL + "[local]\nlbcs = 'LBC1'\n"), CLIError,
            r"exit 2: .*case.toml: \[local\]: key 'lbcs' is not known: allowed are \[.*'lbc'"),
    Refusal(CASES, "run of a case with a bad [local] value",
            refused(*RUN, case=LOCAL + "[local]\nlbc = 'LBC9'\n"), CLIError,
            r"exit 2: .*case.toml: \[local\]: .*LBC9"),
    Refusal(CASES, "run of a corner case with other load stepping at the global stage",
            refused(*RUN, case=CORNER + "[global]\nincrement = 0.1\n"), CLIError,
            r"exit 2: .*\[global\] increment: 0.1 is not allowed with stage = 'global': the "
            r"corner square runs as `skwrinkle global` runs it"),
    Refusal(CASES, "run of a local case too large for this machine",
            refused(*RUN, case=LOCAL + "[local]\ndensity = 1000\n"), CLIError,
            r"exit 2: .*case.toml: \[local\] density = 1000: the local model would have .* "
                      r"GiB .*: choose \[local\] density \d+ or less \(or skwrinkle run --force"),
    Refusal(CASES, "run of a conventional case too large for this machine",
            refused(*RUN, case=CORNER + '[analysis]\nstage = "conventional"\n'
                    '[conventional]\ndensity = 1000\n'), CLIError,
            r"exit 2: .*case.toml: \[conventional\] density = 1000: the conventional model"),
    Refusal(CASES, "run of a global case with a checkpoint",
            refused(*RUN, case=CORNER + '[solver]\ncheckpoint = "run.npz"\n'), CLIError,
            r"exit 2: .*\[solver\] checkpoint: a checkpoint .* is for the shell solves of the "
            r"local and conventional stages"),
    Refusal(CASES, "run of a case whose checkpoint exists, without resume",
            refused(*RUN, case=LOCAL + '[solver]\ncheckpoint = "run.npz"\n',
                    before=[file("run.npz", b"x")]), CLIError,
            r"exit 2: .*case.toml: \[solver\] checkpoint: run.npz exists: add resume = true "
            r"to go on from it"),
    Refusal(CASES, "run with --out that is a file",
            cli(*RUN[:2], "--out", "a_file", before=[file("a_file"),
                                                     file("case.toml", CORNER.encode())]),
            CLIError, r"exit 2: skwrinkle run: error: --out a_file is a file, not a folder"),
    Refusal(CASES, "run of a case whose [output] folder is a file",
            cli("run", "case.toml", before=[file("taken"), file(
                "case.toml", (CORNER + '[output]\nfolder = "taken"\n').encode())]),
            CLIError, r"exit 2: .*case.toml: \[output\] folder: taken is a file, not a folder"),
    # ------------------------------------------------------------ skwrinkle sweep
    Refusal(CASES, "sweep without --vary", refused(*SWEEP, case=CORNER), CLIError,
            r"exit 2: skwrinkle sweep: error: --vary KEY=V1,V2 is needed"),
    Refusal(CASES, "sweep of a case file that does not exist",
            refused("sweep", "nope.toml", "--vary", "T2=1,2"), CLIError,
            r"exit 2: .*CASE.toml case file 'nope.toml' does not exist"),
    Refusal(CASES, "--vary without values", refused(*SWEEP, "--vary", "thickness", case=CORNER),
            CLIError, r"exit 2: .*--vary thickness: is not allowed: give KEY=V1,V2"),
    Refusal(CASES, "--vary of the same key twice",
            refused(*SWEEP, "--vary", "T2=1,2", "--vary", "T2=3", case=CORNER), CLIError,
            r"exit 2: .*'T2' is varied twice"),
    Refusal(CASES, "--vary of an unknown parameter",
            refused(*SWEEP, "--vary", "thicknes=0.01,0.02", case=CORNER), CLIError,
            r"exit 2: .*\[problem\].parameters: key 'thicknes' is not known"),
    Refusal(CASES, "--vary of an unknown table",
            refused(*SWEEP, "--vary", "mesh.size=1,2", case=CORNER), CLIError,
            r"exit 2: .*--vary mesh.size: table 'mesh' is not allowed"),
    Refusal(CASES, "--vary with a value its key refuses (checked for every case first)",
            refused(*SWEEP, "--vary", "thickness=0.01,-1", case=CORNER), CLIError,
            r"exit 2: .*--vary thickness=-1: case.toml: \[problem\].parameters: t = -1 is not "
            r"allowed"),
    Refusal(CASES, "sweep of a case with a checkpoint",
            refused(*SWEEP, "--vary", "local.seed=0,1",
                    case=LOCAL + '[solver]\ncheckpoint = "run.npz"\n'), CLIError,
            r"exit 2: .*\[solver\] checkpoint: a sweep writes no checkpoints"),
    Refusal(CASES, "--jobs 0", refused(*SWEEP, "--vary", "T2=1,2", "--jobs", "0", case=CORNER),
            CLIError, r"exit 2: .*argument --jobs: '0' is not allowed: an integer >= 1"),
    Refusal(CASES, "--jobs two", refused(*SWEEP, "--vary", "T2=1,2", "--jobs", "two",
                                         case=CORNER),
            CLIError, r"exit 2: .*argument --jobs: 'two' is not allowed: an integer >= 1"),
    Refusal(CASES, "--jobs and --dask both",
            refused(*SWEEP, "--vary", "T2=1,2", "--jobs", "2", "--dask", "tcp://127.0.0.1:1",
                    case=CORNER), CLIError, r"exit 2: .*--jobs and --dask exclude each other"),
    Refusal(CASES, "--dask of a scheduler that does not answer",
            refused(*SWEEP, "--vary", "T2=1,2", "--dask", "tcp://127.0.0.1:9", case=CORNER,
                    patches=[("skwrinkle.studies.sweep.DASK_TIMEOUT", 1)]), CLIError,
            r"exit 2: .*--dask tcp://127.0.0.1:9: cannot reach the Dask scheduler"),
    Refusal(CASES, "sweep with --cache that is a file",
            refused(*SWEEP, "--vary", "T2=1,2", case=CORNER, before=[file("cache")]), CLIError,
            r"exit 2: .*cache = 'cache' is a file, not a folder"),
    Refusal(CASES, "sweep with --cache inside a file",
            refused("sweep", "case.toml", "--out", "out", "--cache", "a_file/cache", "--vary",
                    "T2=1,2", case=CORNER, before=[file("a_file")]), CLIError,
            r"exit 2: .*--cache a_file/cache cannot be a folder: a_file is a file"),
    Refusal(CASES, "sweep with --out that is a file",
            cli("sweep", "case.toml", "--vary", "T2=1,2", "--out", "a_file",
                before=[file("a_file"), file("case.toml", CORNER.encode())]),
            CLIError, r"exit 2: .*--out a_file is a file, not a folder"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    with pytest.raises(row.error, match=row.match):
        row.call()


def test_the_solves_guarded_are_the_cli_tables_and_ours():
    assert set(SOLVES).isdisjoint(MORE_SOLVES)
