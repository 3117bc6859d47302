"""Reading a mesh file with trimesh: STL (ASCII and binary), OBJ, PLY, glTF/GLB.

A file holding several meshes (a glTF scene, an OBJ of several objects) is flattened into one
mesh with each node's transform applied. The raw vertices and faces come back as the file has
them (no merging, no repair): :mod:`twin.part.mesh_checks` checks them and names indices of the
file. Writing: binary STL (``mesh.stl`` of a part folder).
"""

import os
import struct
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from twin.exceptions import FileFormatError
from twin.files import write_bytes_atomic

MESH_SUFFIXES: tuple[str, ...] = (".stl", ".obj", ".ply", ".gltf", ".glb")
"""The mesh files a part can be read from."""
_STL_HEADER_BYTES = 84


def is_mesh_file(path: Path) -> bool:
    """Whether ``path`` is named like a mesh file (:data:`MESH_SUFFIXES`)."""
    return path.suffix.lower() in MESH_SUFFIXES


def read_mesh_file(path: str | os.PathLike[str]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The vertices (V, 3) and faces (F, 3) of the mesh file at ``path``, in the file's units.

    Raises:
        FileFormatError: not a mesh file trimesh can read (the suffix, or trimesh's reason),
            or one that holds no triangles.
        OSError: the file cannot be read.

    """
    file = Path(path)
    where = str(file)
    if not is_mesh_file(file):
        raise FileFormatError(
            where,
            None,
            f"not a mesh file: {file.suffix or 'no suffix'}; a part is read from "
            + ", ".join(MESH_SUFFIXES),
        )
    with open(file, "rb"):  # an unreadable file is an OSError, not a format problem
        pass
    import trimesh  # here: importing it takes a second, and most commands need no mesh

    try:
        scene = trimesh.load_scene(str(file), process=False)
    except Exception as exc:  # trimesh's parsers raise what their format's library raises
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise FileFormatError(where, None, f"not a mesh trimesh can read: {reason}") from None
    meshes = [g for g in scene.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
    if not meshes:
        if not scene.geometry and not _empty_of_its_kind(file):
            raise FileFormatError(
                where, None, f"not a mesh: trimesh found no {file.suffix.lower()[1:]} data in it"
            )
        raise FileFormatError(where, None, "empty mesh: it holds no triangles")
    vertices = np.concatenate([np.asarray(m.vertices, dtype=np.float64) for m in meshes])
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    faces = np.concatenate(
        [np.asarray(m.faces, dtype=np.int64) + o for m, o in zip(meshes, offsets, strict=True)]
    )
    return vertices, faces


def _empty_of_its_kind(file: Path) -> bool:
    """Whether ``file`` is a well-formed STL or OBJ of no triangles (not some other data)."""
    suffix = file.suffix.lower()
    with open(file, "rb") as handle:
        head = handle.read(_STL_HEADER_BYTES)
        size = os.fstat(handle.fileno()).st_size
    if suffix == ".obj":  # OBJ is text: any text without faces is an empty OBJ
        return all(byte >= 0x20 or byte in b"\t\n\r" for byte in head)
    if suffix != ".stl":
        return False
    if len(head) == _STL_HEADER_BYTES and size == _STL_HEADER_BYTES:
        return struct.unpack("<I", head[80:84])[0] == 0
    return head.lstrip().lower().startswith(b"solid") and size < _STL_HEADER_BYTES + 1024


def write_mesh_stl(
    path: str | os.PathLike[str], vertices_mm: NDArray[np.float64], faces: NDArray[np.int64]
) -> Path:
    """Write the mesh as binary STL [mm], atomically (temp file + rename)."""
    import trimesh

    mesh = trimesh.Trimesh(vertices_mm, faces, process=False)
    return write_bytes_atomic(path, mesh.export(file_type="stl"))
