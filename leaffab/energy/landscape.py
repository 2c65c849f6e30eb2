"""The energy landscape along the uniform path (docs/model.md §5; paper Figs 1d, 2, 4a).

The crease energy ``E = 1/2 sum_j k_j (rho_j - rest_j)^2`` (paper eq. energy) is evaluated along the
uniform grasping path; its stable states (local minima, a branch end included), the peak between
the open and the closed minimum, the energy gaps ``dE_g = E_peak - E_open``,
``dE_r = E_peak - E_closed`` and the ratio ``xi = (dE_g - dE_r) / (dE_g + dE_r)`` follow.

On the uniform path every crease of one role folds alike, so the energy is a quadratic in the four
role angles, ``E(psi) = sum_r [K_r rho_r^2 / 2 - S_r rho_r + T_r]`` with ``K_r = sum k_j``,
``S_r = sum k_j rest_j`` and ``T_r = sum k_j rest_j^2 / 2`` over the creases of role r. The path does
not depend on the rest angles, so over a plane of rest angles (:func:`xi_map`) the energies are a
few array operations on one sampled path.

Extrema are located without scipy.optimize: importing it costs about 0.3 s, three times the start-up
budget of ``leaffab landscape``. A grid extremum is refined by repeated zooming (a dense resample of
its bracket, which on a smooth branch is unimodal at that scale); ``tests/test_landscape.py`` checks
the result against ``scipy.optimize.minimize_scalar``.

Energies in J (1 N mm = 1 mJ), angles in radians unless a name says ``_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.energy.springs import CREASE_ROLES, CreaseSprings, rest_angles_rad
from leaffab.errors import LeaffabError
from leaffab.kinematics.uniform import UniformPath, role_angles, sample_uniform_path

DEFAULT_POINTS = 2001
"""Samples of the uniform path in :func:`landscape` (0.07 deg apart for n = 5)."""

MAP_POINTS = 577
"""Samples of the uniform path per rest-angle pair in :func:`xi_map` (0.25 deg apart for n = 5)."""

MIN_MAP_STEP_DEG = 0.1
"""Finest :func:`xi_map` grid: 1801 x 1801 pairs take about half a minute; a finer step would run
for hours or exhaust memory (time and memory grow as 1 / step^2)."""

_ZOOM_SAMPLES = 21
_ZOOM_ROUNDS = 6
"""Each zoom round resamples the bracket at 21 points and keeps the two intervals around the best
one: a factor 10 per round, so 6 rounds take a 0.14 deg bracket below 1e-6 deg."""


@dataclass(frozen=True)
class RoleQuadratic:
    """Energy coefficients per crease role, in the order of ``CREASE_ROLES`` (N mm/rad, N mm, N mm).

    ``E_mJ = sum_r (K_r rho_r^2 / 2 - S_r rho_r + T_r)``.
    """

    K: tuple[float, float, float, float]
    S: tuple[float, float, float, float]
    T: tuple[float, float, float, float]

    @classmethod
    def from_springs(cls, springs: CreaseSprings) -> RoleQuadratic:
        k, r = springs.k_Nmm_per_rad, springs.rest_rad
        K, S, T = [], [], []
        for role in CREASE_ROLES:
            m = springs.mask(role)
            K.append(float(k[m].sum()))
            S.append(float((k[m] * r[m]).sum()))
            T.append(float((k[m] * r[m] ** 2).sum() / 2))
        return cls(tuple(K), tuple(S), tuple(T))

    def energy_J(self, angles: dict[str, np.ndarray]) -> np.ndarray:
        """Energy for the role angles ``angles`` (as returned by :func:`role_angles`)."""
        e = 0.0
        for role, K, S, T in zip(CREASE_ROLES, self.K, self.S, self.T):
            if K == 0:
                continue
            # about the stiffness-weighted mean rest, so a minimum at E = 0 is not lost to cancellation
            mean = S / K
            e = e + 0.5 * K * (angles[role] - mean) ** 2 + max(T - 0.5 * S * mean, 0.0)
        return np.asarray(e) / 1000.0


@dataclass(frozen=True)
class Extremum:
    """A located minimum or peak of E(psi).

    ``phase`` is "open" (psi < 0), "flat" (psi = 0) or "closed" (psi > 0). ``at_branch_end`` marks a
    minimum at the end of a branch, where panels meet (open end: the boundary creases fold shut,
    rho_B = -180 deg; closed end: the main creases fold shut, rho_M = 180 deg); it still counts as a
    stable state because the path cannot go further.
    """

    psi_rad: float
    energy_J: float
    phase: str
    at_branch_end: bool = False

    @property
    def psi_deg(self) -> float:
        return math.degrees(self.psi_rad)

    def as_json(self) -> dict:
        return {"psi_deg": self.psi_deg, "energy_J": self.energy_J}


@dataclass(frozen=True, eq=False)
class Landscape:
    """E(psi) along the uniform path and what it implies (docs/model.md §5).

    Attributes
    ----------
    path
        The sampled path.
    energy_J
        Energy at each sample.
    minima
        Every local minimum of E along the path, in psi order (stable states, branch ends included).
    open_min, closed_min
        The lowest minimum with psi < 0 and with psi > 0; None where that phase has none.
    flat_min
        A minimum exactly at the flat state, or None.
    peak
        Highest E between the open and the closed minimum; None unless both exist.
    delta_E_g_J, delta_E_r_J, xi
        Energy to trigger the grasp, to release it, and their ratio; None unless bistable.
    rest_main_deg, rest_boundary_deg
        The rest angles used.
    """

    path: UniformPath
    energy_J: np.ndarray
    minima: tuple[Extremum, ...]
    open_min: Extremum | None
    closed_min: Extremum | None
    flat_min: Extremum | None
    peak: Extremum | None
    delta_E_g_J: float | None
    delta_E_r_J: float | None
    xi: float | None
    rest_main_deg: float
    rest_boundary_deg: float

    @property
    def bistable(self) -> bool:
        return self.peak is not None

    @property
    def stable_states(self) -> int:
        """Number of phases (open, flat, closed) holding a minimum: 2 when bistable, else 1."""
        return sum(m is not None for m in (self.open_min, self.flat_min, self.closed_min))

    def as_json(self) -> dict:
        """The object ``leaffab landscape --json`` prints (keys fixed by the issue's Contract)."""
        p = self.path

        def ext(e):
            return None if e is None else e.as_json()

        return {
            "open_min": ext(self.open_min),
            "closed_min": ext(self.closed_min),
            "peak": ext(self.peak),
            "delta_E_g_J": self.delta_E_g_J,
            "delta_E_r_J": self.delta_E_r_J,
            "xi": self.xi,
            "stable_states": self.stable_states,
            "minima": [
                {**m.as_json(), "phase": m.phase, "at_branch_end": m.at_branch_end} for m in self.minima
            ],
            "path": {
                "psi_deg": np.degrees(p.psi_rad).tolist(),
                "rho_main_deg": np.degrees(p.rho_main_rad).tolist(),
                "rho_boundary_deg": np.degrees(p.rho_boundary_rad).tolist(),
                "rho_sub_deg": np.degrees(p.rho_sub_rad).tolist(),
                "energy_J": self.energy_J.tolist(),
            },
        }


def _check_stiff(q: RoleQuadratic) -> None:
    if not any(k > 0 for k in q.K):
        raise LeaffabError(
            "[creases]: every crease has zero stiffness, so the energy is 0 along the whole path; "
            "give a kappa or kappa_per_width > 0"
        )


def _zoom(energy, lo, hi, sign: float):
    """Locate the extremum of ``sign * energy`` on the brackets [lo, hi] (arrays, vectorised).

    ``energy(psi)`` must broadcast over a trailing sample axis. The bracket ends are samples of every
    round, so an extremum at an end is returned exactly there.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    t = np.linspace(0.0, 1.0, _ZOOM_SAMPLES)
    for _ in range(_ZOOM_ROUNDS):
        psi = lo[..., None] + (hi - lo)[..., None] * t
        k = np.argmin(sign * energy(psi), axis=-1)[..., None]
        lo_new = np.take_along_axis(psi, np.maximum(k - 1, 0), -1)[..., 0]
        hi_new = np.take_along_axis(psi, np.minimum(k + 1, _ZOOM_SAMPLES - 1), -1)[..., 0]
        best = np.take_along_axis(psi, k, -1)[..., 0]
        lo, hi = lo_new, hi_new
    return best, energy(best[..., None])[..., 0]


def _phase(psi: float) -> str:
    return "open" if psi < 0 else ("closed" if psi > 0 else "flat")


def _locate(path: UniformPath, E: np.ndarray, energy, k: int, sign: float) -> tuple[float, float]:
    """Refine the grid extremum at sample k (sign +1 minimum, -1 maximum).

    Off the branch points one bracket spans both neighbours; at psi = 0 (the kink) and at the two
    branch ends each adjacent interval is searched on its own, since E is smooth only within a branch.
    """
    psi = path.psi_rad
    last = psi.size - 1
    if k not in (0, path.i_flat, last):
        brackets = [(psi[k - 1], psi[k + 1])]
    else:
        brackets = [(psi[k - 1], psi[k])] if k > 0 else []
        brackets += [(psi[k], psi[k + 1])] if k < last else []
    lo, hi = np.array(brackets).T
    x, e = _zoom(energy, lo, hi, sign)
    j = int(np.argmin(sign * e))
    if sign * E[k] <= sign * e[j]:
        return float(psi[k]), float(E[k])
    return float(x[j]), float(e[j])


def local_minima(E: np.ndarray) -> np.ndarray:
    """Boolean mask of the local minima of sampled E along its last axis (ends count one-sided)."""
    E = np.asarray(E)
    left = np.ones(E.shape, dtype=bool)
    right = np.ones(E.shape, dtype=bool)
    left[..., 1:] = E[..., 1:] < E[..., :-1]
    right[..., :-1] = E[..., :-1] <= E[..., 1:]
    return left & right


def landscape_for_springs(
    springs: CreaseSprings, alpha: float, *, points: int = DEFAULT_POINTS, rest_main_deg: float = math.nan,
    rest_boundary_deg: float = math.nan,
) -> Landscape:
    """The landscape of given crease springs on the uniform path of central angle ``alpha``."""
    q = RoleQuadratic.from_springs(springs)
    _check_stiff(q)
    path = sample_uniform_path(alpha, points=points)

    def energy(psi):
        return q.energy_J(role_angles(psi, alpha))

    E = q.energy_J(path.role_angles())
    last = E.size - 1
    minima = []
    for k in np.flatnonzero(local_minima(E)):
        x, e = _locate(path, E, energy, int(k), +1.0)
        at_end = x in (path.psi_rad[0], path.psi_rad[-1])
        minima.append((int(k), Extremum(x, e, _phase(x), at_branch_end=at_end and k in (0, last))))

    def lowest(phase):
        cands = [(m.energy_J, k, m) for k, m in minima if m.phase == phase]
        return min(cands, key=lambda c: c[0])[1:] if cands else (None, None)

    ko, open_min = lowest("open")
    kc, closed_min = lowest("closed")
    _, flat_min = lowest("flat")
    peak = dEg = dEr = xi = None
    if open_min is not None and closed_min is not None:
        kp = ko + 1 + int(np.argmax(E[ko + 1 : kc]))
        x, e = _locate(path, E, energy, kp, -1.0)
        peak = Extremum(x, e, _phase(x))
        dEg = peak.energy_J - open_min.energy_J
        dEr = peak.energy_J - closed_min.energy_J
        xi = (dEg - dEr) / (dEg + dEr)
    return Landscape(
        path=path,
        energy_J=E,
        minima=tuple(m for _, m in minima),
        open_min=open_min,
        closed_min=closed_min,
        flat_min=flat_min,
        peak=peak,
        delta_E_g_J=dEg,
        delta_E_r_J=dEr,
        xi=xi,
        rest_main_deg=rest_main_deg,
        rest_boundary_deg=rest_boundary_deg,
    )


def _check_rest(name: str, value: float | None) -> None:
    if value is not None and not (math.isfinite(value) and -180.0 <= value <= 180.0):
        raise LeaffabError(f"{name}: must be a rest angle in [-180, 180] deg, got {value:g}")


def landscape(
    design, *, springs: CreaseSprings, rest_main_deg: float | None = None, rest_boundary_deg: float | None = None,
    points: int = DEFAULT_POINTS,
) -> Landscape:
    """Energy landscape of ``design`` with the crease springs ``springs`` along the uniform path
    (docs/model.md §5); :func:`leaffab.asbuilt.landscape` gives it the springs of the laminate as cut.

    ``rest_main_deg`` / ``rest_boundary_deg`` are the rest angles ``springs`` were made with when
    they override the design's (they are checked and recorded here). ``points`` samples seed the
    search; every extremum is then located to 1e-6 of the sample spacing (1e-7 deg with the
    default 2001).
    """
    check_landscape_options(rest_main_deg=rest_main_deg, rest_boundary_deg=rest_boundary_deg, points=points)
    rm = design.main.rest_angle_deg if rest_main_deg is None else rest_main_deg
    rb = design.boundary.rest_angle_deg if rest_boundary_deg is None else rest_boundary_deg
    return landscape_for_springs(
        springs, design.pattern.alpha_rad, points=points, rest_main_deg=float(rm), rest_boundary_deg=float(rb)
    )


def check_landscape_options(*, rest_main_deg: float | None, rest_boundary_deg: float | None, points: int) -> None:
    """The options of :func:`landscape`, checked before any springs are made."""
    _check_rest("--rest-main", rest_main_deg)
    _check_rest("--rest-boundary", rest_boundary_deg)
    if points < 11:
        raise LeaffabError(f"--points: need at least 11 samples of the path, got {points}")
    from leaffab.limits import check_landscape_points

    check_landscape_points(points)


@dataclass(frozen=True, eq=False)
class XiMap:
    """dE_g, dE_r and xi over a grid of rest angles (paper Fig 2c).

    Arrays are indexed ``[i, j]`` for ``rest_main_deg[i]``, ``rest_boundary_deg[j]``; energies in J,
    NaN where the design is not bistable. ``stable_states`` counts phases holding a minimum.
    """

    rest_main_deg: np.ndarray
    rest_boundary_deg: np.ndarray
    delta_E_g_J: np.ndarray
    delta_E_r_J: np.ndarray
    xi: np.ndarray
    stable_states: np.ndarray
    path_points: int

    @property
    def bistable(self) -> np.ndarray:
        return np.isfinite(self.xi)


def _parabolic(E: np.ndarray, k: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """Vertex value of the parabola through samples k-1, k, k+1 along the last axis of E, or the
    sample itself where ``keep`` (branch points, where E has a kink or an end)."""
    P = E.shape[-1]
    km = np.clip(k - 1, 0, P - 1)[..., None]
    kp = np.clip(k + 1, 0, P - 1)[..., None]
    e0 = np.take_along_axis(E, k[..., None], -1)[..., 0]
    em = np.take_along_axis(E, km, -1)[..., 0]
    ep = np.take_along_axis(E, kp, -1)[..., 0]
    curv = em - 2 * e0 + ep
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.clip(0.5 * (em - ep) / curv, -1.0, 1.0)
        v = e0 - 0.25 * (em - ep) * d
    return np.where(keep | (curv == 0) | ~np.isfinite(v), e0, v)


def xi_map(design, *, springs: CreaseSprings, step_deg: float = 1.0, points: int = MAP_POINTS) -> XiMap:
    """dE_g, dE_r and xi over rest_main in [0, 180] deg x rest_boundary in [-180, 0] deg.

    Vectorised over the whole grid: with the role angles of one sampled path, E at every grid point
    and sample is ``Q(psi) - a_i rho_M(psi) - b_i rho_S(psi) - c_j rho_B(psi)`` (up to a constant per
    grid point, which no energy difference sees). Minima and the peak are found on the samples as
    in :func:`landscape` and their energies refined by the parabola through their neighbours, except
    at psi = 0 and the branch ends, where the sample is kept (E has a kink or an end there). With the
    default ``points`` this reproduces :func:`landscape` to about 1e-6 relative in dE. Only the
    stiffnesses of ``springs`` are used (the rest angles are the grid's).
    """
    check_xi_step(step_deg)
    count = int(math.floor(180.0 / step_deg + 1e-9)) + 1
    rest_main = np.arange(count) * step_deg
    rest_boundary = -rest_main[::-1]
    q = RoleQuadratic.from_springs(springs)
    _check_stiff(q)
    alpha = design.pattern.alpha_rad
    path = sample_uniform_path(alpha, points=points)
    K = dict(zip(CREASE_ROLES, q.K))
    ang = path.role_angles()
    Q = sum(0.5 * K[r] * ang[r] ** 2 for r in CREASE_ROLES)
    rests = [rest_angles_rad(design, rest_main_deg=float(v), rest_boundary_deg=0.0) for v in rest_main]
    a = np.array([K["main_inner"] * r["main_inner"] - K["main_outer"] * r["main_outer"] for r in rests])
    b = np.array([K["sub"] * r["sub"] for r in rests])
    c = K["boundary"] * np.radians(rest_boundary)
    # (i, p) part, then the boundary term broadcast over j: the whole grid in two array operations.
    base = (Q[None, :] - a[:, None] * path.rho_main_rad - b[:, None] * path.rho_sub_rad) / 1000.0
    cb = c[:, None] * path.rho_boundary_rad[None, :] / 1000.0

    ni, nj, P, i0 = count, count, len(path), path.i_flat
    out_g = np.full((ni, nj), np.nan)
    out_r = np.full((ni, nj), np.nan)
    states = np.zeros((ni, nj), dtype=np.int8)
    idx = np.arange(P)
    branch_point = np.zeros(P, dtype=bool)
    branch_point[[0, i0, P - 1]] = True
    block = max(1, int(2_000_000 // (nj * P)))
    for s in range(0, ni, block):
        E = base[s : s + block, None, :] - cb[None, :, :]
        mins = local_minima(E)
        e_open = np.where(mins[..., :i0], E[..., :i0], np.inf)
        e_closed = np.where(mins[..., i0 + 1 :], E[..., i0 + 1 :], np.inf)
        ko = np.argmin(e_open, axis=-1)
        kc = i0 + 1 + np.argmin(e_closed, axis=-1)
        has_o = np.isfinite(np.take_along_axis(e_open, ko[..., None], -1)[..., 0])
        has_c = np.isfinite(np.take_along_axis(e_closed, (kc - i0 - 1)[..., None], -1)[..., 0])
        states[s : s + block] = has_o.astype(np.int8) + has_c + mins[..., i0]
        between = (idx > ko[..., None]) & (idx < kc[..., None])
        kp = np.argmax(np.where(between, E, -np.inf), axis=-1)
        e_o = _parabolic(E, ko, branch_point[ko])
        e_c = _parabolic(E, kc, branch_point[kc])
        e_p = _parabolic(E, kp, branch_point[kp])
        bi = has_o & has_c
        out_g[s : s + block] = np.where(bi, e_p - e_o, np.nan)
        out_r[s : s + block] = np.where(bi, e_p - e_c, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        xi = (out_g - out_r) / (out_g + out_r)
    return XiMap(rest_main, rest_boundary, out_g, out_r, xi, states, P)


def check_xi_step(step_deg: float) -> None:
    """The grid step of :func:`xi_map`, checked before any springs are made."""
    if not (math.isfinite(step_deg) and MIN_MAP_STEP_DEG <= step_deg <= 180):
        raise LeaffabError(f"--step: must be in [{MIN_MAP_STEP_DEG:g}, 180] deg, got {step_deg:g}")


def xi_csv(m: XiMap) -> str:
    """The ``leaffab xi-map --csv`` table: one row per grid point, empty cells where not bistable."""

    def f(v: float) -> str:
        return "" if not math.isfinite(v) else format(float(v), ".10g")

    rows = ["rest_main_deg,rest_boundary_deg,delta_E_g_J,delta_E_r_J,xi"]
    for i, rm in enumerate(m.rest_main_deg):
        for j, rb in enumerate(m.rest_boundary_deg):
            rows.append(
                f"{format(float(rm), '.10g')},{format(float(rb), '.10g')},"
                f"{f(m.delta_E_g_J[i, j])},{f(m.delta_E_r_J[i, j])},{f(m.xi[i, j])}"
            )
    return "\n".join(rows) + "\n"
