"""Design-level views of the as-built model: the energy landscape, the xi map and the cut layers
of a design, each on the springs or plan of the laminate as cut (docs/model.md §5, §8)."""

from __future__ import annotations

from leaffab.asbuilt.model import AsBuilt, solve


def _as_built(design, as_built: AsBuilt | None) -> AsBuilt:
    return solve(design) if as_built is None else as_built


def landscape(design, *, rest_main_deg: float | None = None, rest_boundary_deg: float | None = None,
              points: int | None = None, as_built: AsBuilt | None = None):
    """Energy landscape of ``design`` along the uniform path (docs/model.md §5), with the springs of
    the laminate as cut: ``as_built`` (default :func:`solve` of ``design``) is the laminate;
    ``design`` may differ from its design in crease values only (a calibration applied).

    Examples
    --------
    >>> from leaffab.design import load_design
    >>> from leaffab.resources import template_path
    >>> ls = landscape(load_design(template_path("theory-identical-kappa")))
    >>> ls.stable_states, round(ls.peak.psi_deg, 6)
    (2, 0.0)
    """
    from leaffab.energy import landscape as E

    points = E.DEFAULT_POINTS if points is None else points
    E.check_landscape_options(rest_main_deg=rest_main_deg, rest_boundary_deg=rest_boundary_deg, points=points)
    ab = _as_built(design if as_built is None else as_built.design, as_built)
    springs = ab.springs_of(design, rest_main_deg=rest_main_deg, rest_boundary_deg=rest_boundary_deg)
    return E.landscape(design, springs=springs, rest_main_deg=rest_main_deg, rest_boundary_deg=rest_boundary_deg,
                       points=points)


def xi_map(design, *, step_deg: float = 1.0, points: int | None = None, as_built: AsBuilt | None = None):
    """dE_g, dE_r and xi over the rest-angle plane (:func:`leaffab.energy.landscape.xi_map`) with
    the stiffnesses of the laminate as cut."""
    from leaffab.energy import landscape as E

    E.check_xi_step(step_deg)
    ab = _as_built(design, as_built)
    return E.xi_map(design, springs=ab.springs_of(design), step_deg=step_deg,
                    points=E.MAP_POINTS if points is None else points)


def fabricate(design, *, kerf_mm: float | None = None, suggest: bool = True, as_built: AsBuilt | None = None):
    """Every layer of ``design`` as cut (:func:`leaffab.fabrication.cutset.leaf_layers` on the plan,
    covers and perforations of the as-built model), compensated for the kerf.

    ``kerf_mm`` overrides ``[fabrication].kerf_mm``. A design refused for a physical reason names a
    change that makes it cut, tried first on the whole chain (``suggest=False`` skips the trying).
    """
    from leaffab.errors import naming_design_file
    from leaffab.fabrication.refusal import Refusal, with_suggestion

    def attempt(d, ab=None):
        ab = solve(d) if ab is None else ab
        from leaffab.fabrication.cutset import leaf_layers

        return leaf_layers(ab.require_plan(), ab.covers, ab.springs.perforations, kerf_mm=kerf_mm, springs=ab.springs)

    with naming_design_file(design):
        try:
            return attempt(design, as_built)
        except Refusal as exc:
            if not suggest:
                raise
            raise with_suggestion(exc, design, attempt) from None
