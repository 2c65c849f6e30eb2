"""Rigid-origami path solver for the leaf-out pattern after Tachi (paper eqs. Loop and rotation,
section "Rigid origami simulation"; docs/model.md §3 and §4).

The state is the vector rho_O = [rho_M1, rho_B1, ..., rho_Mn, rho_Bn] of the 2n fold angles at the
centre vertex O; each cell's sub and outer main creases follow its main crease through the Miura
vertex (:mod:`leaffab.kinematics.miura`), so they never enter the solver. The only constraint is the
loop closure ``F(rho_O) = I`` at O: three residuals ``r`` (the skew part of F, eq. rotation).

Each step follows the paper's Euler step with drift correction,

    Delta rho = [I - A+ A] Delta rho_0 - A+ [xi; 0],      A = [C; S],

where C = dr/drho is the 3 x 2n closure Jacobian and the selector rows S embed the constraints
``Delta rho_k = Delta rho_C`` for the controlled main creases and ``Delta rho_l = 0`` for creases held
at a bound. With the controlled increments on the right-hand side this is the minimum-norm increment
of the free angles, ``Delta rho_U = -C_U+ (C_fixed Delta rho_fixed + r)``, and the controlled creases
move by exactly the step. Newton corrections then bring the closure residual under the tolerance,
projecting the predicted state onto the nearest closed one (see :func:`_solve_step`). A free crease that would leave its mountain/valley range (0 <= rho_M <= pi,
-pi <= rho_B <= 0) is held at the bound and the step is solved again without it; it is released
again whenever the step would move it back inside. Angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.kinematics import uniform

START_RHO_MAIN_RAD = math.radians(7.1)
"""The paper's start state: rho_M = 7.1 deg on the uniform closed branch ((7.1, -3.6) deg for n = 5)."""

CLOSURE_TOL = 1e-10
"""Every accepted state has max |F - I| below this."""

_MAX_NEWTON = 12
_RANK_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class RigidPath:
    """A folding path: one row per step, the first being the start state.

    Attributes
    ----------
    n_cell
        Number of cells; alpha = pi / n_cell.
    controlled_cells
        Cell numbers (1..n) whose main creases are driven.
    step_rad
        Control increment per step.
    control_rad
        Accumulated control at each step (0 at the start).
    rho_main_rad, rho_boundary_rad
        ``(steps, n)``: inner main angle of cell k and boundary angle k (between cells k and k+1)
        in column k - 1.
    closure_residual
        max |F - I| of each state.
    held
        ``(steps, 2n)`` booleans in rho_O order: creases held at a mountain/valley bound in that step.
    stop_reason
        Why the path ends.
    """

    n_cell: int
    controlled_cells: tuple[int, ...]
    step_rad: float
    control_rad: np.ndarray
    rho_main_rad: np.ndarray
    rho_boundary_rad: np.ndarray
    closure_residual: np.ndarray
    held: np.ndarray
    stop_reason: str

    @property
    def alpha_rad(self) -> float:
        return math.pi / self.n_cell

    @property
    def rho_o(self) -> np.ndarray:
        """``(steps, 2n)`` states in rho_O order."""
        out = np.empty((len(self.control_rad), 2 * self.n_cell))
        out[:, 0::2] = self.rho_main_rad
        out[:, 1::2] = self.rho_boundary_rad
        return out


def _chis(rho_o: np.ndarray, alpha: float) -> np.ndarray:
    """All chi_j = Rx(rho_j) Rz(alpha) as an (N, 3, 3) array."""
    c, s = np.cos(rho_o), np.sin(rho_o)
    ca, sa = math.cos(alpha), math.sin(alpha)
    chi = np.zeros((rho_o.size, 3, 3))
    chi[:, 0, 0] = ca
    chi[:, 0, 1] = -sa
    chi[:, 1, 0] = c * sa
    chi[:, 1, 1] = c * ca
    chi[:, 1, 2] = -s
    chi[:, 2, 0] = s * sa
    chi[:, 2, 1] = s * ca
    chi[:, 2, 2] = c
    return chi


def closure_and_jacobian(rho_o, alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """F, r(F) and the analytic Jacobian C = dr/drho_O (3 x N).

    With prefix products P_j = chi_1 ... chi_j, ``dF/drho_j = P_(j-1) Rx'(rho_j) Rz(alpha) chi_(j+1)
    ... chi_N = [a_j]x F``, where ``a_j = P_(j-1) e_1`` is crease j's axis in the frame of the first
    panel (Rx fixes e_1). Column j of C is the skew part of ``[a_j]x F``, read as in eq. rotation.
    """
    rho_o = np.asarray(rho_o, dtype=float)
    chi = _chis(rho_o, alpha)
    axes = np.empty((rho_o.size, 3))
    P = np.eye(3)
    for j in range(rho_o.size):
        axes[j] = P[:, 0]
        P = P @ chi[j]
    F = P
    # The cross-product matrices [a_j]x of all creases, stacked, so that one matmul gives every dF/drho_j.
    ax, ay, az = axes[:, 0], axes[:, 1], axes[:, 2]
    K = np.zeros((rho_o.size, 3, 3))
    K[:, 0, 1], K[:, 0, 2] = -az, ay
    K[:, 1, 0], K[:, 1, 2] = az, -ax
    K[:, 2, 0], K[:, 2, 1] = -ay, ax
    M = K @ F
    C = np.stack(
        [(M[:, 1, 0] - M[:, 0, 1]) / 2, (M[:, 2, 1] - M[:, 1, 2]) / 2, (M[:, 0, 2] - M[:, 2, 0]) / 2]
    )
    r = np.array([(F[1, 0] - F[0, 1]) / 2, (F[2, 1] - F[1, 2]) / 2, (F[0, 2] - F[2, 0]) / 2])
    return F, r, C


def _residual(F: np.ndarray) -> float:
    return float(np.abs(F - np.eye(3)).max())


def bounds_rad(n_cell: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds in rho_O order: main creases are valleys in [0, pi], boundary
    creases mountains in [-pi, 0] (the paper keeps the assignment)."""
    lo = np.zeros(2 * n_cell)
    hi = np.zeros(2 * n_cell)
    lo[1::2] = -math.pi
    hi[0::2] = math.pi
    return lo, hi


def start_state(n_cell: int, *, psi_rad: float | None = None) -> np.ndarray:
    """rho_O on the uniform path: at ``psi_rad``, or on the closed branch at rho_M = 7.1 deg."""
    alpha = math.pi / n_cell
    if psi_rad is None:
        # rho_M exactly 7.1 deg (not via psi and back, which costs a few ulps).
        rm = START_RHO_MAIN_RAD
        rb = float(uniform.rho_boundary(uniform.psi_from_rho_main(rm, alpha, branch="closed")))
    else:
        rm = float(uniform.rho_main(psi_rad, alpha))
        rb = float(uniform.rho_boundary(psi_rad))
    out = np.empty(2 * n_cell)
    out[0::2] = rm
    out[1::2] = rb
    return out


class _NoStep(Exception):
    pass


def _pinv_rows(C_U: np.ndarray) -> np.ndarray:
    """Moore-Penrose inverse of the 3 x m free Jacobian; refuses a rank below 3."""
    s = np.linalg.svd(C_U, compute_uv=False)
    if s.size < 3 or s[-1] <= _RANK_TOL * max(s[0], 1e-300):
        raise _NoStep("the free creases no longer span the three closure constraints")
    return np.linalg.pinv(C_U)


def _solve_step(x: np.ndarray, fixed: dict[int, float], alpha: float, lo, hi, tol: float):
    """One Euler step with drift correction and Newton correction, holding ``fixed`` (index -> value)
    and holding further creases at their bound until none is violated."""
    N = x.size
    held: dict[int, float] = {}
    while True:
        target = dict(fixed)
        target.update(held)
        idx_fixed = np.array(sorted(target), dtype=int)
        free = np.array([j for j in range(N) if j not in target], dtype=int)
        if free.size < 3:
            raise _NoStep("fewer than three free creases remain")
        _, r, C = closure_and_jacobian(x, alpha)
        y = x.copy()
        d_fixed = np.array([target[j] for j in idx_fixed]) - x[idx_fixed]
        y[idx_fixed] = x[idx_fixed] + d_fixed
        # Euler predictor, drift term xi = r(x): the minimum-norm free increment (module docstring).
        y[free] = x[free] - _pinv_rows(C[:, free]) @ (C[:, idx_fixed] @ d_fixed + r)
        # Newton correction as a projection of the predicted point p onto the closed states: each
        # iterate solves the linearised closure at y for the increment from p of least norm, so the
        # limit is the nearest closed state to p. That point does not depend on where the residual
        # of the closure product is read (the panel it starts from), so a mirror-symmetric path
        # stays symmetric; a plain -C+ r(y) correction would break the symmetry at O(step^4).
        p = y.copy()
        for _ in range(_MAX_NEWTON):
            F, r, C = closure_and_jacobian(y, alpha)
            res = _residual(F)
            if res < tol:
                break
            y[free] = p[free] - _pinv_rows(C[:, free]) @ (r + C[:, free] @ (p[free] - y[free]))
        else:
            raise _NoStep(f"the Newton correction did not close the loop (residual {res:.1e})")
        # One more correction costs little and takes the residual and the distance from the
        # nearest closed state to rounding level instead of leaving them at the tolerance.
        polished = y.copy()
        polished[free] = p[free] - _pinv_rows(C[:, free]) @ (r + C[:, free] @ (p[free] - y[free]))
        F, _, _ = closure_and_jacobian(polished, alpha)
        if _residual(F) <= res:
            y, res = polished, _residual(F)
        bad = [int(j) for j in free if y[j] < lo[j] or y[j] > hi[j]]
        if not bad:
            return y, res, sorted(held)
        for j in bad:
            held[j] = lo[j] if y[j] < lo[j] else hi[j]


def _crease_name(j: int) -> str:
    return f"{'M' if j % 2 == 0 else 'B'}{j // 2 + 1}"


def simulate(
    n_cell: int,
    controlled_cells,
    *,
    step_rad: float,
    max_steps: int | None = None,
    start_psi_rad: float | None = None,
    tol: float = CLOSURE_TOL,
) -> RigidPath:
    """Fold along the path on which the controlled cells' main creases advance by ``step_rad`` per
    step (the paper's Fig 5 simulations; identical Delta rho_C for every controlled cell).

    Parameters
    ----------
    n_cell
        Number of cells, >= 3.
    controlled_cells
        Nonempty set of cell numbers 1..n; all n cells give the uniform mode.
    step_rad
        Control increment Delta rho_C per step, > 0 (folding towards the closed state).
    max_steps
        At most this many steps after the start; default: until the path ends by itself.
    start_psi_rad
        Start on the uniform path at this Euler angle; default the paper's start, rho_M = 7.1 deg on
        the closed branch.
    tol
        Closure tolerance (max |F - I|) enforced at every step.

    Returns
    -------
    RigidPath
        Ends when a controlled crease would pass its bound (180 deg), when no valid step exists, or
        after ``max_steps``; ``stop_reason`` says which.

    Examples
    --------
    >>> import math
    >>> p = simulate(5, [1, 2], step_rad=math.radians(1.0), max_steps=3)
    >>> len(p.control_rad), p.stop_reason
    (4, 'reached the step limit (3 steps)')
    """
    n = int(n_cell)
    if n < 3:
        raise ValueError("n_cell must be >= 3")
    cells = tuple(sorted(set(int(c) for c in controlled_cells)))
    if not cells or cells[0] < 1 or cells[-1] > n:
        raise ValueError(f"controlled cells must be a nonempty subset of 1..{n}")
    if not step_rad > 0:
        raise ValueError("step_rad must be > 0")
    alpha = math.pi / n
    lo, hi = bounds_rad(n)
    x = start_state(n, psi_rad=start_psi_rad)
    F, _, _ = closure_and_jacobian(x, alpha)
    if _residual(F) >= tol:
        raise ValueError("the start state does not close the loop")
    ctrl_idx = [2 * (c - 1) for c in cells]
    start_ctrl = x[ctrl_idx].copy()
    states, residuals, helds = [x], [_residual(F)], [np.zeros(2 * n, dtype=bool)]
    k = 0
    while True:
        if max_steps is not None and k >= max_steps:
            reason = f"reached the step limit ({max_steps} steps)"
            break
        # Accumulated from the start so that every controlled crease moves by exactly k steps.
        target = start_ctrl + (k + 1) * step_rad
        if np.any(target > hi[ctrl_idx]):
            reason = "the controlled main creases reached their bound (180 deg)"
            break
        try:
            y, res, held = _solve_step(x, dict(zip(ctrl_idx, target)), alpha, lo, hi, tol)
        except _NoStep as exc:
            locked = [_crease_name(j) for j in np.flatnonzero(helds[-1])]
            where = f"; held at a bound: {', '.join(locked)}" if locked else ""
            reason = f"no valid step: {exc}{where}"
            break
        k += 1
        x = y
        h = np.zeros(2 * n, dtype=bool)
        h[held] = True
        states.append(y)
        residuals.append(res)
        helds.append(h)
    rho = np.array(states)
    return RigidPath(
        n_cell=n,
        controlled_cells=cells,
        step_rad=float(step_rad),
        control_rad=np.arange(len(states)) * float(step_rad),
        rho_main_rad=rho[:, 0::2].copy(),
        rho_boundary_rad=rho[:, 1::2].copy(),
        closure_residual=np.array(residuals),
        held=np.array(helds),
        stop_reason=reason,
    )
