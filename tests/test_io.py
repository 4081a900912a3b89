"""Atomic writes: nothing half-written is left behind, the usual file mode is kept."""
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
