"""lesph.io.tables: numeric CSV tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lesph import io as lio


# --------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------


def test_csv_roundtrip_exact(tmp_path):
    columns = ["step", "time", "E_kin", "flag"]
    rows = [
        [0, 0.0, 1.0 / 3.0, True],
        [1, 0.1 + 0.2, 1e-300, False],
        [2**52, np.float64(2.0 / 7.0), float("nan"), 1],
        [-3, float("inf"), -0.0, np.int64(5)],
        [4, np.float32(0.1), 5e-324, 0],
    ]
    path = tmp_path / "diag.csv"
    lio.write_csv(path, columns, rows)

    text = path.read_text()
    lines = text.splitlines()
    assert lines[0] == "step,time,E_kin,flag"
    assert lines[1] == "0,0.0,0.3333333333333333,1"
    assert lines[3].startswith(f"{2**52},{float(2.0 / 7.0)!r},nan,1")

    rcols, rrows = lio.read_csv(path)
    assert rcols == columns
    assert len(rrows) == len(rows)
    for got, want in zip(rrows, rows):
        assert all(type(v) is float for v in got)
        for g, w in zip(got, want):
            w = float(w)
            if math.isnan(w):
                assert math.isnan(g)
            else:
                assert g == w and math.copysign(1.0, g) == math.copysign(1.0, w)
    assert rrows[4][1] == float(np.float32(0.1))


def test_csv_header_only_and_errors(tmp_path):
    path = tmp_path / "h.csv"
    lio.write_csv(path, ["a", "b"], [])
    assert lio.read_csv(path) == (["a", "b"], [])

    with pytest.raises(ValueError, match="row 1"):
        lio.write_csv(tmp_path / "x.csv", ["a", "b"], [[1, 2], [3]])
    with pytest.raises(ValueError, match="'b'"):
        lio.write_csv(tmp_path / "x.csv", ["a", "b"], [[1, "2.5"]])   # label that looks numeric
    with pytest.raises(ValueError, match="'b'"):
        lio.write_csv(tmp_path / "x.csv", ["a", "b"], [[1, None]])
    with pytest.raises(ValueError, match="duplicate"):
        lio.write_csv(tmp_path / "x.csv", ["a", "a"], [])
    assert not (tmp_path / "x.csv").exists()

    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n3\n")
    with pytest.raises(ValueError, match="bad.csv"):
        lio.read_csv(bad)
    lab = tmp_path / "labels.csv"
    lio.write_csv(lab, ["a", "limit"], [[1, "acoustic"], [2.5, "force,t_end"]])
    assert lio.read_csv(lab) == (["a", "limit"], [[1.0, "acoustic"], [2.5, "force,t_end"]])
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(ValueError, match="empty"):
        lio.read_csv(empty)
