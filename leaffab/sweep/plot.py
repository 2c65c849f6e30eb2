"""The maps of a sweep: where the designs cut (and the reason where not), and h*, h_trigger,
h_escape, xi and the leaf's mass over two swept keys (one key: against it). Rows whose other swept
keys differ fall on the same point of the map and are drawn over each other; the title says so."""

from __future__ import annotations

import math

from leaffab.errors import LeaffabError

PANELS = (("h_star_m", "h* (mm)", 1000.0), ("h_trigger_m", "h_trigger (mm)", 1000.0),
          ("h_escape_m", "h_escape (mm)", 1000.0), ("xi", "xi", 1.0), ("leaf_mass_g", "leaf mass (g)", 1.0))
_MARKERS = ("x", "v", "s", "D", "P", "^", "<", ">", "*")


def _axis(rows, key):
    """Numeric values of ``key`` per row, and tick labels when the key is not a number."""
    values = [r.get(key) for r in rows]
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return [float(v) for v in values], None
    labels = sorted({str(v) for v in values})
    pos = {label: i for i, label in enumerate(labels)}
    return [float(pos[str(v)]) for v in values], labels


def _choose_axes(swept: tuple[str, ...], axes) -> tuple[str, ...]:
    if axes is None:
        return swept[:2]
    for a in axes:
        if a not in swept:
            raise LeaffabError(f"--axes {','.join(axes)}: {a!r} is not a swept key of these results "
                               f"(swept: {', '.join(swept) or 'none'})")
    if len(axes) not in (1, 2) or len(set(axes)) != len(axes):
        raise LeaffabError(f"--axes {','.join(axes)}: expected one or two different swept keys")
    return tuple(axes)


def sweep_maps(rows: list[dict], swept: tuple[str, ...], *, axes=None, fmt: str = "png") -> bytes:
    """One figure: the cut map and one panel per quantity of :data:`PANELS`."""
    from leaffab.plots.output import figure_bytes, new_figure

    if not rows:
        raise LeaffabError("the results hold no row to draw")
    if not swept:
        raise LeaffabError("the results name no swept key to draw the maps over")
    chosen = _choose_axes(swept, axes)
    others = [k for k in swept if k not in chosen]
    x, xlabels = _axis(rows, chosen[0])
    if len(chosen) > 1:
        y, ylabels = _axis(rows, chosen[1])
    else:
        y, ylabels = None, None
    fig = new_figure((12.0, 7.2))
    grid = fig.subplots(2, 3)
    ax = grid[0][0]
    plane_y = y if y is not None else [0.0] * len(rows)
    ok = [i for i, r in enumerate(rows) if r.get("cuts")]
    ax.scatter([x[i] for i in ok], [plane_y[i] for i in ok], c="tab:green", s=30, label="cuts")
    reasons = sorted({r.get("refusal_reason") or "other" for r in rows if not r.get("cuts")})
    for k, reason in enumerate(reasons):
        bad = [i for i, r in enumerate(rows) if not r.get("cuts") and (r.get("refusal_reason") or "other") == reason]
        ax.scatter([x[i] for i in bad], [plane_y[i] for i in bad], c="tab:red", marker=_MARKERS[k % len(_MARKERS)],
                   s=34, label=f"refused: {reason}")
    ax.set_title("where leaffab cut makes it")
    ax.legend(loc="best", fontsize=6)
    _label(ax, chosen, xlabels, ylabels, one_d=y is None)
    for ax, (column, title, factor) in zip([a for row in grid for a in row][1:], PANELS):
        vals = [r.get(column) for r in rows]
        have = [i for i, v in enumerate(vals) if isinstance(v, (int, float)) and math.isfinite(v)]
        none = [i for i in range(len(rows)) if i not in set(have)]
        if y is None:
            order = sorted(have, key=lambda i: x[i])
            ax.plot([x[i] for i in order], [vals[i] * factor for i in order], "o-", ms=3, c="tab:blue")
            ax.set_ylabel(title)
        else:
            if have:
                sc = ax.scatter([x[i] for i in have], [y[i] for i in have], c=[vals[i] * factor for i in have],
                                cmap="viridis", s=34, marker="s")
                fig.colorbar(sc, ax=ax, shrink=0.85)
            if none:
                ax.scatter([x[i] for i in none], [y[i] for i in none], facecolors="none", edgecolors="0.6", s=30,
                           marker="s", label="none")
                ax.legend(loc="best", fontsize=6)
        ax.set_title(title + ("" if y is not None else ""))
        _label(ax, chosen, xlabels, ylabels, one_d=y is None, quantity=title)
    title = f"sweep of {len(rows)} designs"
    if others:
        title += f" (rows that differ in {', '.join(others)} are drawn over each other)"
    fig.suptitle(title, fontsize=10)
    return figure_bytes(fig, fmt)


def _label(ax, chosen, xlabels, ylabels, *, one_d: bool, quantity: str | None = None) -> None:
    ax.set_xlabel(chosen[0])
    if xlabels is not None:
        ax.set_xticks(range(len(xlabels)), xlabels, fontsize=6, rotation=30)
    if one_d:
        if quantity is None:
            ax.set_yticks([])
        return
    ax.set_ylabel(chosen[1])
    if ylabels is not None:
        ax.set_yticks(range(len(ylabels)), ylabels, fontsize=6)
