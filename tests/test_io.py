"""Atomic writes: nothing half-written is left behind, the usual file mode is kept; the
deprecated script loader still works."""
import json
import os

import numpy as np
import pytest

from skwrinkle.io import atomic_write, save_json


def test_atomic_write_replaces_only_on_success(tmp_path):
    target = tmp_path / "result.json"
    save_json(target, {"a": np.float64(1.5), "b": np.arange(3), "c": float("nan")})
    assert json.loads(target.read_text()) == {"a": 1.5, "b": [0, 1, 2], "c": None}
    with pytest.raises(RuntimeError):
        with atomic_write(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert json.loads(target.read_text())["a"] == 1.5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_written_files_have_the_usual_mode(tmp_path):
    umask = os.umask(0o022)
    try:
        path = save_json(tmp_path / "x.json", {})
    finally:
        os.umask(umask)
    assert (path.stat().st_mode & 0o777) == 0o644


def test_load_script_still_loads_a_file_but_is_deprecated(tmp_path):
    from skwrinkle.io import load_script

    (tmp_path / "script.py").write_text("ANSWER = 42\n")
    with pytest.warns(DeprecationWarning, match="load_script is deprecated"):
        module = load_script(tmp_path / "script.py", "_skwrinkle_test_script")
    assert module.ANSWER == 42
