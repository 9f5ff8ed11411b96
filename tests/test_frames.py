"""Results as DataFrames: the same numbers as the rows and as modes.csv (an independent writer)."""

from __future__ import annotations

import pandas as pd
import pytest

from fem_rodmatrix.frames import modes_frame, points_frame
from fem_rodmatrix.study import load_study
from fem_rodmatrix.sweep import run_sweep


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("frames")
    return run_sweep(load_study("template", ["eta.points=3"]), out, log=lambda *_: None), out


def test_points_frame_has_one_row_per_point_with_the_rows_values(swept):
    rows, _ = swept
    frame = points_frame(rows)
    assert len(frame) == len(rows) == 2 * 2 * 3  # cases x ends x eta
    assert frame["f_cr"].tolist() == [r["f_cr"] for r in rows]
    assert frame["critical_n"].dtype.kind == "i" and "modes" not in frame


def test_modes_frame_equals_the_modes_csv_written_by_the_sweep(swept):
    rows, out = swept
    frame = modes_frame(rows)
    table = pd.read_csv(out / "modes.csv")
    assert len(frame) == len(table) == sum(len(r["modes"]) for r in rows)
    assert frame["f"].tolist() == pytest.approx(table["f"].tolist(), rel=1e-15)  # CSV keeps repr digits
    assert (frame["n"].to_numpy() == table["n"].to_numpy()).all()
    assert frame.groupby("point_id")["f"].apply(lambda f: f.is_monotonic_increasing).all()
