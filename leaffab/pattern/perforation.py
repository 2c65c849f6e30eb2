"""The PET perforation rule (docs/model.md §6), shared by the energy model and the cut
generator so that the geometry that is cut is the geometry that is modelled.

The covered length ``l`` is where the strip is across the crease and bonded on both sides
(:func:`leaffab.fabrication.stiffener.pet_covers`, from the laminate's geometry). The older rule
here, a strip stopping short of each end where the crease meets other creases by
``clearance / sin(theta)`` (theta the smallest angle to a neighbouring crease there), is only an
upper bound of it (:func:`crease_perforation`), used as the first guess of that computation. On
the covered length ``l`` lie ``m = floor(l / (c + g))`` cuts of length c with bridges g between them,
the block centred; ``w_eff = l - m c``. Lengths in mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.errors import LeaffabError


@dataclass(frozen=True)
class Perforation:
    """Layout of one PET strip, in mm along the crease from its first vertex.

    ``covered`` is (start, end) of the strip; ``cuts`` the (start, end) of every cut.
    """

    crease_length_mm: float
    covered: tuple[float, float]
    cuts: tuple[tuple[float, float], ...]

    @property
    def covered_length_mm(self) -> float:
        return self.covered[1] - self.covered[0]

    @property
    def n_cuts(self) -> int:
        return len(self.cuts)

    @property
    def w_eff_mm(self) -> float:
        """Effective width: covered length less the total cut length."""
        return self.covered_length_mm - sum(b - a for a, b in self.cuts)


def end_stop_mm(clearance_mm: float, theta_rad: float | None) -> float:
    """Distance a strip stops short of a vertex: ``clearance / sin(theta)``, 0 for a free end."""
    if theta_rad is None or clearance_mm == 0:
        return 0.0
    return clearance_mm / math.sin(theta_rad)


def perforate(
    crease_length_mm: float,
    *,
    stop_start_mm: float,
    stop_end_mm: float,
    cut_length_mm: float,
    gap_mm: float,
    name: str = "crease",
) -> Perforation:
    """Lay out the cuts on one crease.

    Examples
    --------
    >>> p = perforate(30.0, stop_start_mm=0.8507, stop_end_mm=0.0, cut_length_mm=1.0, gap_mm=11.5)
    >>> p.n_cuts, round(p.w_eff_mm, 4)
    (2, 27.1493)
    """
    return perforate_span(crease_length_mm, (stop_start_mm, crease_length_mm - stop_end_mm),
                          cut_length_mm=cut_length_mm, gap_mm=gap_mm, name=name)


def perforate_span(crease_length_mm: float, span: tuple[float, float], *, cut_length_mm: float, gap_mm: float,
                   name: str = "crease") -> Perforation:
    """Lay out the cuts on the covered span ``(start, end)`` (mm along the crease): ``m =
    floor(l / (c + g))`` cuts, the block of m cuts and m - 1 bridges centred on it.

    Examples
    --------
    >>> p = perforate_span(30.0, (9.0, 26.0), cut_length_mm=1.0, gap_mm=11.5)
    >>> p.n_cuts, p.cuts, p.w_eff_mm
    (1, ((17.0, 18.0),), 16.0)
    """
    lo, hi = float(span[0]), float(span[1])
    covered = hi - lo
    if covered <= 0:
        raise LeaffabError(
            f"[pet] {name}: clearance_mm leaves no covered length on a {crease_length_mm:g} mm crease"
        )
    pitch = cut_length_mm + gap_mm
    if cut_length_mm > 0:
        from leaffab.limits import check_perforation_cuts

        # Before the cut list is built: 1e-9 mm cuts and bridges would be billions of tuples.
        check_perforation_cuts(covered / pitch, covered_mm=covered, cut_length_mm=cut_length_mm, gap_mm=gap_mm,
                               name=name)
    m = int(math.floor(covered / pitch + 1e-12))
    if cut_length_mm == 0:
        m = 0
    block = m * cut_length_mm + max(m - 1, 0) * gap_mm
    first = lo + (covered - block) / 2
    cuts = tuple((first + i * pitch, first + i * pitch + cut_length_mm) for i in range(m))
    return Perforation(crease_length_mm, (lo, hi), cuts)


def smallest_neighbour_angles(pattern, edge: int) -> tuple[float | None, float | None]:
    """Smallest angle (rad) between crease ``edge`` and another crease at each of its two vertices;
    None where no other crease meets it (a free end)."""
    v = pattern.vertices_mm
    a, b = pattern.edges[edge]
    out = []
    for here, there in ((a, b), (b, a)):
        d0 = v[there] - v[here]
        best = None
        for j, (p, q) in enumerate(pattern.edges):
            if j == edge or pattern.edges_role[j] == "free" or here not in (p, q):
                continue
            other = q if p == here else p
            d1 = v[other] - v[here]
            cosang = float(np.dot(d0, d1) / (np.linalg.norm(d0) * np.linalg.norm(d1)))
            ang = math.acos(max(-1.0, min(1.0, cosang)))
            best = ang if best is None else min(best, ang)
        out.append(best)
    return out[0], out[1]


def crease_perforation(pattern, edge: int, pet) -> Perforation:
    """The perforation of crease ``edge`` of ``pattern`` under the ``[pet]`` settings ``pet``."""
    t0, t1 = smallest_neighbour_angles(pattern, edge)
    role = pattern.edges_role[edge]
    return perforate(
        float(pattern.edge_lengths_mm[edge]),
        stop_start_mm=end_stop_mm(pet.clearance_mm, t0),
        stop_end_mm=end_stop_mm(pet.clearance_mm, t1),
        cut_length_mm=pet.cut_length_mm,
        gap_mm=pet.gap_mm,
        name=f"{role} crease {pattern.edges_cell[edge]}",
    )
