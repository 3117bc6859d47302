"""Paint masks of a part folder: the faces NOT to paint (``[[mask]]`` of ``part.toml``).

A masked face still catches and blocks paint; it is left out of the score. Each mask is
evaluated on the faces' centroids and own normals (counter-clockwise winding) in the
work-object frame [mm]; a face is painted when no mask takes it (docs/architecture.md §5):

- ``box``: the centroid inside ``min_mm`` .. ``max_mm`` (edges included);
- ``normal_cone``: the normal within ``half_angle_deg`` of ``axis``;
- ``labels``: a text file of one label per face (line k = face k); faces whose label is in
  ``exclude`` are not painted.
"""

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from twin.exceptions import FileFormatError
from twin.part.face_geometry import face_centroids, face_cross
from twin.text_input import read_text_file

MASK_KINDS: tuple[str, ...] = ("box", "normal_cone", "labels")
_LABEL_BYTES_PER_FACE = 256
"""The most bytes a label line may take on average (bounds the label file's size)."""


@dataclass(frozen=True)
class BoxMask:
    """Faces whose centroid lies in the box ``min_mm`` .. ``max_mm`` (work-object frame)."""

    min_mm: tuple[float, float, float]
    max_mm: tuple[float, float, float]

    def masked(self, centroids_mm: NDArray[np.float64], normals: NDArray[np.float64]) -> NDArray:
        """Which faces the mask takes (F,)."""
        low, high = np.array(self.min_mm), np.array(self.max_mm)
        return np.all((centroids_mm >= low) & (centroids_mm <= high), axis=1)


@dataclass(frozen=True)
class NormalConeMask:
    """Faces whose unit normal lies within ``half_angle_deg`` of the unit ``axis``."""

    axis: tuple[float, float, float]
    half_angle_deg: float

    def masked(self, centroids_mm: NDArray[np.float64], normals: NDArray[np.float64]) -> NDArray:
        """Which faces the mask takes (F,)."""
        return normals @ np.array(self.axis) >= math.cos(math.radians(self.half_angle_deg))


@dataclass(frozen=True)
class LabelMask:
    """Faces whose label (one per face, in ``file``) is one of ``exclude``."""

    file: Path
    exclude: tuple[str, ...]

    def masked(self, centroids_mm: NDArray[np.float64], normals: NDArray[np.float64]) -> NDArray:
        """Which faces the mask takes (F,).

        Raises:
            FileFormatError: the file does not hold one label per face.
            OSError: the file cannot be read.

        """
        count = centroids_mm.shape[0]
        text = read_text_file(self.file, max_bytes=_LABEL_BYTES_PER_FACE * count + 1024)
        labels = [line.strip() for line in text.splitlines()]
        if len(labels) != count:
            raise FileFormatError(
                str(self.file), None, f"{len(labels)} labels for {count} faces (one line each)"
            )
        return np.isin(np.array(labels, dtype=object), list(self.exclude))


PaintMask = BoxMask | NormalConeMask | LabelMask


def parse_masks(entries: object, folder: Path, where: str) -> tuple[PaintMask, ...]:
    """The ``[[mask]]`` tables of ``part.toml`` (``where``) as masks; label files in ``folder``.

    Raises:
        FileFormatError: not a list of tables, an unknown kind or key, a bad value (naming
            the mask's number and the key).

    """
    if not isinstance(entries, list):
        raise FileFormatError(where, None, "mask: expected [[mask]] tables")
    return tuple(_parse_mask(entry, k, folder, where) for k, entry in enumerate(entries, 1))


def _parse_mask(entry: Any, number: int, folder: Path, where: str) -> PaintMask:
    name = f"mask {number}"
    if not isinstance(entry, dict):
        raise FileFormatError(where, None, f"{name}: expected a table")
    kind = entry.get("kind")
    keys = {"box": {"min_mm", "max_mm"}, "normal_cone": {"axis", "half_angle_deg"}}
    keys["labels"] = {"file", "exclude"}
    if kind not in keys:
        raise FileFormatError(
            where, None, f"{name}: kind {kind!r}; expected one of {', '.join(MASK_KINDS)}"
        )
    given = set(entry) - {"kind"}
    if given != keys[kind]:
        missing, unknown = keys[kind] - given, given - keys[kind]
        problem = f"missing {', '.join(sorted(missing))}" if missing else ""
        problem += ("; " if missing and unknown else "") + (
            f"unknown {', '.join(sorted(unknown))}" if unknown else ""
        )
        raise FileFormatError(where, None, f"{name} ({kind}): {problem}")
    if kind == "box":
        low = _vector(entry["min_mm"], f"{name}.min_mm", where)
        high = _vector(entry["max_mm"], f"{name}.max_mm", where)
        if any(a > b for a, b in zip(low, high, strict=True)):
            raise FileFormatError(where, None, f"{name}: min_mm {low} is above max_mm {high}")
        return BoxMask(low, high)
    if kind == "normal_cone":
        axis = np.array(_vector(entry["axis"], f"{name}.axis", where))
        length = float(np.linalg.norm(axis))
        angle = entry["half_angle_deg"]
        if length == 0.0:
            raise FileFormatError(where, None, f"{name}.axis: must not be zero")
        if not (_is_number(angle) and 0.0 <= angle <= 180.0):
            raise FileFormatError(where, None, f"{name}.half_angle_deg = {angle!r}: 0 .. 180")
        unit = tuple((axis / length).tolist())
        return NormalConeMask(unit, float(angle))  # type: ignore[arg-type]
    file, exclude = entry["file"], entry["exclude"]
    if not in_folder(file):
        raise FileFormatError(where, None, f"{name}.file = {file!r}: a file name in the folder")
    if not (isinstance(exclude, list) and all(isinstance(e, str) for e in exclude)):
        raise FileFormatError(where, None, f"{name}.exclude: expected a list of labels")
    return LabelMask(folder / file, tuple(exclude))


def in_folder(file: object) -> bool:
    """Whether ``file`` is a relative file name that stays inside the part folder."""
    return (
        isinstance(file, str)
        and bool(file)
        and not (Path(file).is_absolute() or ".." in Path(file).parts)
    )


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _vector(value: object, name: str, where: str) -> tuple[float, float, float]:
    if not (isinstance(value, list) and len(value) == 3 and all(_is_number(v) for v in value)):
        raise FileFormatError(where, None, f"{name} = {value!r}: expected 3 finite numbers")
    return float(value[0]), float(value[1]), float(value[2])  # type: ignore[index]


def painted_faces(
    masks: tuple[PaintMask, ...], vertices_mm: NDArray[np.float64], faces: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """Whether each face is to be painted (F,): no mask takes it.

    Raises:
        FileFormatError, OSError: a label file (see :meth:`LabelMask.masked`).

    """
    centroids = face_centroids(vertices_mm, faces)
    cross = face_cross(vertices_mm, faces)
    normals = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    painted = np.ones(faces.shape[0], dtype=bool)
    for mask in masks:
        painted &= ~mask.masked(centroids, normals)
    return painted
