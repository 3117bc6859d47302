"""The coating specification a part is painted and inspected to (docs/architecture.md §9).

A spec names the nominal dry-film thickness (NDFT), the band the film should stay in, the
maximum DFT, the acceptance rule an inspector applies and whether a rejection fails the run.
Every built-in part carries one (:data:`BUILT_IN_SPECS`); the score, the comparison and the
pictures use the part's spec unless a target is given.
"""

import math
from dataclasses import dataclass, replace

from twin.exceptions import InvalidInputError

ACCEPTANCE_RULES: tuple[str, ...] = ("iso19840", "sspc_pa2")
"""The acceptance rules an inspection can apply (docs/architecture.md §9)."""

ISO_12944_MAX_FACTOR = 3.0
"""Maximum DFT as a multiple of NDFT when a spec gives none (ISO 12944-5's usual limit)."""


@dataclass(frozen=True)
class CoatingSpec:
    """A coating specification.

    Attributes:
        ndft_um: nominal dry-film thickness [um] (SSPC-PA 2: the specified thickness).
        band_low_pct: lower edge of the tolerance band [% of NDFT below it] (SSPC-PA 2's
            restriction level: 20 -> spots down to 80 % of NDFT).
        band_high_pct: upper edge of the tolerance band [% of NDFT above it].
        max_dft_um: maximum DFT [um]; no reading may exceed it.
        rule: the acceptance rule, one of :data:`ACCEPTANCE_RULES`.
        readings_per_area: gauge readings per inspection area, or None for the rule's own
            sampling plan.
        fail_on_reject: whether a rejected inspection fails the run (exit 1).

    """

    ndft_um: float
    band_low_pct: float = 20.0
    band_high_pct: float = 20.0
    max_dft_um: float | None = None
    rule: str = "iso19840"
    readings_per_area: int | None = None
    fail_on_reject: bool = False

    def __post_init__(self) -> None:
        """Check the numbers and the rule.

        Raises:
            InvalidInputError: a number not finite or out of range, an unknown rule.

        """
        _positive("ndft_um", self.ndft_um)
        for name in ("band_low_pct", "band_high_pct"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value < 100.0):
                raise InvalidInputError(f"{name} = {value!r}: must be in [0, 100) %")
        if self.max_dft_um is None:
            object.__setattr__(self, "max_dft_um", ISO_12944_MAX_FACTOR * self.ndft_um)
        _positive("max_dft_um", float(self.max_dft_um))  # type: ignore[arg-type]
        if self.max_dft_um < self.band_high_um:  # type: ignore[operator]
            raise InvalidInputError(
                f"max_dft_um = {self.max_dft_um} is below the band's upper edge "
                f"{self.band_high_um:g} um"
            )
        if self.rule not in ACCEPTANCE_RULES:
            raise InvalidInputError(
                f"rule {self.rule!r} is unknown; valid rules: {', '.join(ACCEPTANCE_RULES)}"
            )
        if self.readings_per_area is not None and self.readings_per_area < 1:
            raise InvalidInputError(
                f"readings_per_area = {self.readings_per_area}: must be at least 1"
            )

    @property
    def band_low_um(self) -> float:
        """Lower edge of the tolerance band [um]."""
        return self.ndft_um * (1.0 - self.band_low_pct / 100.0)

    @property
    def band_high_um(self) -> float:
        """Upper edge of the tolerance band [um]."""
        return self.ndft_um * (1.0 + self.band_high_pct / 100.0)

    def with_target(self, target_um: float | None) -> "CoatingSpec":
        """The same spec with NDFT ``target_um`` (the band kept in %; None: unchanged).

        The maximum DFT follows the target when it was the default (3 x NDFT).

        Raises:
            InvalidInputError: ``target_um`` is not a finite number > 0.

        """
        if target_um is None:
            return self
        _positive("target_um", target_um)
        default_max = math.isclose(self.max_dft_um, ISO_12944_MAX_FACTOR * self.ndft_um)  # type: ignore[arg-type]
        return replace(
            self,
            ndft_um=float(target_um),
            max_dft_um=None if default_max else self.max_dft_um,
        )


def _positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise InvalidInputError(f"{name} = {value!r}: must be a finite number > 0 [um]")


BUILT_IN_SPECS: dict[str, CoatingSpec] = {
    # The demo raster (brush 2 at 400 mm/s, 100 mm pitch) is designed for 25 um: F / (v p).
    "flat_panel": CoatingSpec(ndft_um=25.0),
    "box": CoatingSpec(ndft_um=30.0),
    "curved_panel": CoatingSpec(ndft_um=30.0),
    "angle_bracket": CoatingSpec(ndft_um=30.0),
}
"""The coating spec of each built-in part (the twin's own choice of numbers)."""


def spec_for_part(part: str, target_um: float | None = None) -> CoatingSpec:
    """The coating spec part ``part`` is scored, compared, inspected and drawn to.

    The one lookup of a part's spec: the built-in part's (:data:`BUILT_IN_SPECS`), with NDFT
    ``target_um`` when one is given (``--target-um``; None: the part's own). A part of one's own
    (a mesh part, whose NDFT its ``part.toml`` gives) has the default band and limits around
    ``target_um``.

    Raises:
        InvalidInputError: a part that is not built in without ``target_um`` (the message lists
            the parts, as an unknown workpiece's does), or ``target_um`` not a finite number > 0.

    """
    spec = BUILT_IN_SPECS.get(part)
    if spec is None:
        if target_um is None:
            raise InvalidInputError(
                f"unknown workpiece {part!r}; known: {', '.join(BUILT_IN_SPECS)}"
            )
        _positive("target_um", target_um)
        return CoatingSpec(ndft_um=float(target_um))
    return spec.with_target(target_um)
