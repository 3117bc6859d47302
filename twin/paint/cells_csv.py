"""The film per surface cell as a CSV file (``twin score --cells-out``, docs/architecture.md §5).

Line 1 is ``# paint-twin cells v1`` followed by a JSON object (the part, the frame, the cell
count, the target DFT and where the film came from), line 2 the header
``x_mm,y_mm,z_mm,nx,ny,nz,area_mm2,dft_um``, then one row per cell in the part's cell order:
the centre [mm] and the unit normal in the work-object frame, the area [mm^2] and the dry film
[um]. The file is written atomically, in chunks of rows.
"""

import io
import json
import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from twin.files import write_chunks_atomic
from twin.paint.workpieces import Workpiece

CELLS_MAGIC = "# paint-twin cells v1"
CELL_COLUMNS = ("x_mm", "y_mm", "z_mm", "nx", "ny", "nz", "area_mm2", "dft_um")
CELL_FORMATS = ("%.4f", "%.4f", "%.4f", "%.6f", "%.6f", "%.6f", "%.6f", "%.4f")
ROWS_PER_CHUNK = 1 << 16


def cells_csv_chunks(
    workpiece: Workpiece, dft_um: ArrayLike, target_um: float, source: str
) -> Iterator[bytes]:
    """The cells CSV of a film ``dft_um`` (N,) [um] on ``workpiece``, as chunks of bytes.

    Raises:
        InvalidInputError: the film is not one finite value per cell.

    """
    film = workpiece.cell_values(dft_um)
    meta = {
        "workpiece": workpiece.name,
        "frame": "wobj",
        "cells": workpiece.cell_count,
        "target_um": float(target_um),
        "source": source,
    }
    header = f"{CELLS_MAGIC} {json.dumps(meta, separators=(',', ':'))}\n{','.join(CELL_COLUMNS)}\n"
    yield header.encode()
    centres, normals, areas = workpiece.centres_mm, workpiece.normals, workpiece.areas_mm2
    for first in range(0, film.size, ROWS_PER_CHUNK):
        rows = slice(first, first + ROWS_PER_CHUNK)
        table = np.column_stack((centres[rows], normals[rows], areas[rows], film[rows]))
        out = io.BytesIO()
        np.savetxt(out, table, fmt=CELL_FORMATS, delimiter=",")
        yield out.getvalue()


def write_cells_csv(
    path: str | os.PathLike[str],
    workpiece: Workpiece,
    dft_um: ArrayLike,
    target_um: float,
    source: str,
) -> Path:
    """Write the cells CSV atomically (temp file + rename); returns the path.

    Raises:
        InvalidInputError: the film is not one finite value per cell.
        OSError: the file cannot be written.

    """
    return write_chunks_atomic(path, cells_csv_chunks(workpiece, dft_um, target_um, source))
