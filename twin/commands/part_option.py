"""The one ``--part`` option: a built-in part's name, a part folder or a mesh file.

Every command that paints or shows a part takes ``--part`` in this form and resolves it with
:func:`resolve_part` (:func:`twin.part.part_definition`; docs/architecture.md §5), which prints
what the mesh checks warn about on stderr. The string itself is what travels on (to
``twin controller`` in another process, into a rehearsal's stage).
"""

import argparse
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from twin.part import PartDefinition

PART_METAVAR = "PART"
PART_HELP = (
    "the part: a built-in name (flat_panel, box, curved_panel, angle_bracket), a part folder "
    "(twin part import) or a mesh file in mm (.stl, .obj, .ply, .gltf, .glb)"
)


def add_part_argument(
    parser: argparse.ArgumentParser, default: str | None, what: str = "the part to paint"
) -> None:
    """Add ``--part`` (its help says what it is for, the forms and the default)."""
    shown = f" (default {default})" if default else ""
    parser.add_argument(
        "--part", metavar=PART_METAVAR, default=default, help=f"{what}{shown}: {PART_HELP}"
    )


def resolve_part(spec: str, command: str) -> "PartDefinition":
    """The definition of ``--part spec``; its warnings go to stderr as ``twin COMMAND: ...``.

    Raises:
        InvalidInputError: an unknown part (the message lists the built-in parts and what a
            folder or mesh must be).
        FileFormatError, OSError: a bad or unreadable part file.

    """
    from twin.part import part_definition

    definition = part_definition(spec)
    for warning in definition.warnings:
        print(f"twin {command}: warning: {definition.name}: {warning}", file=sys.stderr)
    return definition
