"""``twin score --cells-out``: the film per surface cell, for built-in parts and mesh parts."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.commands.twin_process import PROCESS_TIMEOUT_S, twin_command
from tests.paint.meshes import rectangle
from twin.exceptions import InvalidInputError
from twin.paint import mesh_workpiece
from twin.paint.cells_csv import CELL_COLUMNS, CELLS_MAGIC, write_cells_csv

GOLDEN = Path(__file__).resolve().parents[1] / "golden"


def twin(*argv, cwd):
    return subprocess.run(
        twin_command(*argv), cwd=cwd, capture_output=True, text=True,
        timeout=PROCESS_TIMEOUT_S, check=False,
    )  # fmt: skip


def read_cells(path):
    lines = Path(path).read_text().splitlines()
    assert lines[0].startswith(CELLS_MAGIC + " ")
    meta = json.loads(lines[0][len(CELLS_MAGIC) :])
    assert lines[1] == "x_mm,y_mm,z_mm,nx,ny,nz,area_mm2,dft_um" == ",".join(CELL_COLUMNS)
    return meta, np.loadtxt(lines[2:], delimiter=",", ndmin=2)


@pytest.mark.parametrize(
    ("recording", "part"),
    [("offline_flat_panel", "flat_panel"), ("offline_box_p2p", "box")],
)
def test_cells_out_writes_one_row_per_cell_of_a_built_in_part(tmp_path, recording, part):
    source = GOLDEN / recording / "recording.csv"
    cells = tmp_path / "out" / "cells.csv"  # its folder is created
    done = twin(
        "score", str(source), "--part", part, "--cells-out", str(cells), "--json", cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    score = json.loads(done.stdout)
    meta, table = read_cells(cells)
    assert meta == {
        "workpiece": part,
        "frame": "wobj",
        "cells": table.shape[0],
        "target_um": score["target_dft_um"],
        "source": str(source),
    }
    x, normal, area, dft = table[:, :3], table[:, 3:6], table[:, 6], table[:, 7]
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-5)
    if part == "flat_panel":
        assert table.shape[0] == 500 * 350  # 2 mm cells
        assert np.all(x[:, 2] == 0.0) and x[:, 0].max() < 1000.0
        assert area.sum() == pytest.approx(1000.0 * 700.0, rel=1e-6)
        # The film the score saw: its area-weighted mean (in the file's 4 decimals).
        assert (dft * area).sum() / area.sum() == pytest.approx(score["dft_mean_um"], abs=1e-4)
    assert (dft >= 0).all()


def test_cells_out_refuses_to_overwrite_the_recording(tmp_path):
    source = tmp_path / "recording.csv"
    source.write_bytes((GOLDEN / "offline_box_p2p" / "recording.csv").read_bytes())
    before = source.read_bytes()
    done = twin("score", str(source), "--part", "box", "--cells-out", str(source), cwd=tmp_path)
    assert done.returncode == 2
    assert "--cells-out" in done.stderr and done.stderr.startswith("twin score: error:")
    assert source.read_bytes() == before


def test_a_mesh_part_writes_its_cells_in_the_work_object_frame(tmp_path):
    part = mesh_workpiece(
        "plate", *rectangle((0, 0, 10), (0, 30, 0), (20, 0, 0), 3, 2), cell_mm=4.0
    )
    film = np.arange(part.cell_count, dtype=float)
    path = write_cells_csv(tmp_path / "cells.csv", part, film, 30.0, "test")
    meta, table = read_cells(path)
    assert meta["workpiece"] == "plate" and meta["cells"] == part.cell_count
    np.testing.assert_allclose(table[:, :3], part.centres_mm, atol=5e-5)
    np.testing.assert_allclose(table[:, 3:6], np.tile([0.0, 0.0, -1.0], (part.cell_count, 1)))
    np.testing.assert_allclose(table[:, 6], part.areas_mm2, atol=5e-7)
    np.testing.assert_array_equal(table[:, 7], film)
    with pytest.raises(InvalidInputError, match="one value per cell"):
        write_cells_csv(tmp_path / "short.csv", part, film[:-1], 30.0, "test")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cells.csv"]  # nothing half-written
