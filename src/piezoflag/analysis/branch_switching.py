"""Branch switching at a period doubling (docs/orbits.md §3.6).

At a period-doubling point λ_PD of a branch of period-T orbits (a real Floquet
multiplier μ crosses −1, label ``period_doubling`` of
:func:`~piezoflag.analysis.continuation.continue_orbits`), a branch of
period-2T orbits bifurcates. Both are fixed points of the *second iterate* of
the period map, G₂(x₀, T₂) = (P_{T₂}(x₀) − x₀, y₀(1)) = 0 with T₂ ≈ 2T. At
a smooth (flip) doubling the normal form x ↦ −(1 + σ)x + c x³ (Kuznetsov,
*Elements of Applied Bifurcation Theory*, 3rd ed., §4.4 and §7.3) puts the
period-2T orbit at x₀ ± a v, a ∝ |λ − λ_PD|^{1/2}, on one side of λ_PD, with
v the eigenvector of μ (Φ v = μ v).

:func:`switch_period_doubling`

1. refines λ_PD between the two branch points that bracket it (regula falsi
   on det(Φ + I), to |μ + 1| < 2e-3);
2. steps to λ₁ = λ_PD + δ on the side of ``stop``, δ chosen so that the
   test function is about ``overshoot`` there (from its value at the
   bracketing point on that side), and solves the period-T orbit x₁ at λ₁
   with its eigenvector v (μ ≈ −1.3 for the default overshoot 0.3);
3. shoots for the period-2T orbit at *fixed* λ₁ (:func:`periodic_orbit`,
   multiplicity 2, period 2T) from x₁ + ε v, ε scanned over ``epsilons``
   (both signs, smallest first). At λ₁ ≠ λ_PD the period-T orbit is an
   isolated solution of G₂ (Φ² − I is regular: μ² ≠ 1), so a guess nearer
   the period-2T orbit than x₁ converges to it. An orbit is accepted only as
   a genuine period-2T orbit: its state after one half period,
   P_{T₂/2}(x₀), differs from x₀ by more than ``min_split`` (else Newton fell
   back onto the period-T orbit counted twice); if no ε succeeds, λ₁ moves
   to λ_PD + δ/3 and the scan is repeated;
4. follows the new orbit back towards λ_PD at λ_PD + δ (0.6, 0.35, 0.15)
   (natural steps) and fits split² = c (λ − λ_fit): the normal form's
   square-root law, whose root λ_fit is where the period-2T branch meets the
   period-T one (≈ λ_PD for a smooth doubling);
5. continues it from λ₁ towards ``stop`` with :func:`continue_orbits`
   (multiplicity 2: the metrics average over both base cycles), stopping at
   the first point whose split falls below ``min_split``.

The result is a :class:`Branch` with ``label`` ``period_doubling_<k>`` and
``parent`` the primary's label, its points ordered from λ_PD outwards.

An earlier version solved G₂ with λ free on the hyperplane tᵀ(z − z_PD) = ε
through the branch point (t ⊥ the period-T tangent in the null space of
∂G₂/∂z). At the SSHI doubling of docs/orbits.md §5.1 it always fell back
onto the period-T orbit: there μ moves from −0.52 to −1.52 over ΔU* = 0.03,
so the period-T branch is strongly curved in (x₀, λ) and the null space,
computed at a μ only within 2e-3 of −1, is ill-conditioned; shooting at fixed
λ needs neither.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from piezoflag.analysis.continuation import (
    Bifurcation,
    Branch,
    BranchPoint,
    ContinuationOptions,
    _detect,
    continue_orbits,
    set_parameter,
)
from piezoflag.analysis.orbits import (
    OrbitOptions,
    PeriodicOrbit,
    periodic_orbit,
)
from piezoflag.integrate.variational import period_map
from piezoflag.model.stability import leading_mode
from piezoflag.params.options import SolverOptions

__all__ = ["APPROACH", "SwitchResult", "half_period_split", "switch_period_doubling"]

FloatArray = NDArray[np.float64]

#: The ε of step 3 (docs/orbits.md §3.6), tried smallest first, each with
#: both signs: the distance of the guess from x₁ along the unit vector v.
DEFAULT_EPSILONS: tuple[float, ...] = (3e-3, 1e-2, 3e-2, 1e-1)
#: Fractions of δ at which the new branch is followed back towards λ_PD.
APPROACH: tuple[float, ...] = (0.6, 0.35, 0.15)


@dataclasses.dataclass(frozen=True, kw_only=True, eq=False)
class SwitchResult:
    """The outcome of :func:`switch_period_doubling`.

    Attributes
    ----------
    status : str
        ``"switched"`` (a period-2T branch was found and continued),
        ``"not_switched"`` (no period-2T orbit off the period-T one) or
        ``"no_pd_orbit"`` (the period-T orbit at λ_PD or λ₁ was not found).
    message : str
        What happened, and what to try next when it failed.
    value_pd : float
        λ_PD, the located period doubling.
    multiplier : complex
        The multiplier nearest −1 of the period-T orbit at λ_PD.
    split : float
        max |P_{T₂/2}(x₀) − x₀| of the first period-2T orbit (0 on failure):
        how far the two base cycles of the doubled orbit are apart.
    branch : Branch or None
        The period-2T branch, from λ_PD outwards.
    value_start : float
        λ₁, where the first period-2T orbit was found (NaN on failure).
    epsilon : float
        The ε that found it (signed; NaN on failure).
    splits : tuple of float
        The split of each point of ``branch``.
    value_pd_fit : float
        λ_fit, the root of split² = c (λ − λ_fit) fitted on the points
        between λ_PD and λ₁ (NaN with fewer than two): where the period-2T
        branch meets the period-T one.
    """

    status: str
    message: str
    value_pd: float
    multiplier: complex
    split: float
    branch: Branch | None
    value_start: float = math.nan
    epsilon: float = math.nan
    splits: tuple[float, ...] = ()
    value_pd_fit: float = math.nan


def half_period_split(orbit: PeriodicOrbit) -> float:
    """max |P_{T/2}(x₀) − x₀| over the orbit's unknowns, for a period-2 orbit.

    Zero (to the map's accuracy) for a period-T orbit counted twice; the
    distance between the two base cycles of a genuine period-2T orbit.

    Parameters
    ----------
    orbit
        A converged orbit of multiplicity 2 (its half period is one base
        cycle).

    Returns
    -------
    float

    Examples
    --------
    >>> from piezoflag import FlagParams
    >>> from piezoflag.model.system import FlagSystem
    >>> from piezoflag.integrate.variational import Discrete
    >>> s = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> half_period_split(PeriodicOrbit.from_state(s, s.initial_state(),
    ...     5.6, 1, Discrete.fresh(0)))
    Traceback (most recent call last):
    ...
    ValueError: half_period_split needs an orbit of multiplicity 2 (got 1).
    """
    if orbit.multiplicity != 2:
        raise ValueError(
            "half_period_split needs an orbit of multiplicity 2 "
            f"(got {orbit.multiplicity})."
        )
    half = orbit.period / 2.0
    n = max(round(half / orbit.dt), 1)
    pm = period_map(
        orbit.system,
        orbit.x0,
        half,
        half / n,
        orbit.discrete,
        tangent=False,
        kinks=orbit.locate_kinks,
    )
    act = orbit.active
    return float(np.max(np.abs(pm.x_end[act] - orbit.x0[act])))


def switch_period_doubling(
    branch: Branch,
    bifurcation: Bifurcation,
    stop: float,
    *,
    epsilons: Sequence[float] = DEFAULT_EPSILONS,
    overshoot: float = 0.3,
    min_split: float = 1e-4,
    approach: Sequence[float] = APPROACH,
    options: SolverOptions | None = None,
    continuation: ContinuationOptions | None = None,
    orbit_options: OrbitOptions | None = None,
    callback: Callable[[BranchPoint], None] | None = None,
    label: str = "period_doubling_1",
) -> SwitchResult:
    """Start and continue the period-2T branch at a period doubling of ``branch``.

    Parameters
    ----------
    branch
        The period-T branch (from :func:`continue_orbits`).
    bifurcation
        One of its ``period_doubling`` labels.
    stop
        The λ where the continued period-2T branch ends. The period-2T orbit
        is sought on this side of λ_PD: for a supercritical doubling, the
        side where the period-T orbit is unstable (μ < −1); for a
        subcritical one, the other side.
    epsilons
        Distances of the guess x₁ ± ε v from the period-T orbit along the
        unit eigenvector v of μ (docs/orbits.md §3.6), each > 0.
    overshoot
        How far past −1 the multiplier of the period-T orbit at λ₁ is
        aimed: max(−μ) − 1 ≈ ``overshoot`` there, in (0, 2].
    min_split
        Smallest max |P_{T₂/2}(x₀) − x₀| accepted as a genuine period-2T orbit.
    approach
        Fractions of δ = |λ₁ − λ_PD| in (0, 1), decreasing, at which the
        period-2T orbit is followed back towards λ_PD for the square-root
        fit (step 4; at least one for ``value_pd_fit``).
    options, continuation, orbit_options, callback
        As :func:`continue_orbits` (the continuation of the new branch).
    label
        The new branch's label (its parent is ``branch.label``).

    Returns
    -------
    SwitchResult
        With the period-2T ``branch`` when ``status == "switched"``.

    Examples
    --------
    >>> from piezoflag import FlagParams
    >>> br = Branch(param="u_star", method="natural", points=(), bifurcations=(),
    ...     status="done", message="", flag=FlagParams(u_star=14.5, m_star=0.67,
    ...     h_star=0.3, n_modes=4))
    >>> switch_period_doubling(br, Bifurcation(kind="fold", value=14.0, index=1),
    ...     15.0)
    Traceback (most recent call last):
    ...
    ValueError: bifurcation must be a 'period_doubling' label (got kind='fold').
    """
    _check(branch, bifurcation, epsilons, overshoot, min_split)
    fracs = tuple(approach)
    if not all(isinstance(x, float | int) and 0.0 < x < 1.0 for x in fracs):
        raise ValueError(
            f"approach must be fractions in (0, 1) (got approach={fracs!r})."
        )
    opts = options if options is not None else SolverOptions()
    oo = orbit_options if orbit_options is not None else OrbitOptions()
    co = continuation if continuation is not None else ContinuationOptions()
    a, b = branch.points[bifurcation.index - 1], branch.points[bifurcation.index]
    v_pd, orb_pd = _locate(branch, a, b, bifurcation.value, opts, oo)
    if not orb_pd.converged:
        return _failure(
            "no_pd_orbit",
            f"no period-T orbit at {branch.param}={v_pd:g}: {orb_pd.message}",
            v_pd,
            complex(math.nan),
        )
    mu_pd = complex(orb_pd.floquet[int(np.argmin(np.abs(orb_pd.floquet + 1.0)))])
    if stop == v_pd:
        raise ValueError(f"stop must differ from the doubling at {v_pd:g}.")
    side = 1.0 if stop > v_pd else -1.0
    near = b if (b.value - v_pd) * side > 0 else a
    delta = min(_offset(near, v_pd, overshoot), abs(stop - v_pd))
    found = None
    why = ""
    for d in (delta, delta / 3.0):
        v1 = v_pd + side * d
        found, why = _first_period_two(
            branch, v1, orb_pd, epsilons, min_split, (opts, oo)
        )
        if found is not None:
            break
    if found is None:
        return _failure("not_switched", why, v_pd, mu_pd)
    start, eps, split = found
    back = _approach(branch, start, (v_pd, d, side), fracs, min_split, (opts, oo))
    forward, rest = _forward(branch, start, stop, min_split, (opts, co, oo))
    pts = [*back, (start, split), *forward]
    points = tuple(p for p, _ in pts)
    splits = tuple(s for _, s in pts)
    if callback is not None:
        for p in points:
            callback(p)
    fit = _fit_root(points[: len(back) + 1], splits[: len(back) + 1])
    bifs = _labels(branch, (v_pd, mu_pd), points, len(back), rest, len(forward))
    new = Branch(
        param=branch.param,
        method=co.method,
        points=points,
        bifurcations=bifs,
        status=rest.status,
        message=rest.message,
        flag=branch.flag,
        pairs=branch.pairs,
        label=label,
        parent=branch.label,
    )
    return SwitchResult(
        status="switched",
        message=(
            f"period-2T branch from {branch.param}={v_pd:g} (multiplier "
            f"{mu_pd.real:.4f}): first orbit at {start.value:g} (epsilon "
            f"{eps:g}, split {split:.3g}), {len(points)} points; split^2 "
            f"vanishes at {fit:.6g}"
        ),
        value_pd=v_pd,
        multiplier=mu_pd,
        split=split,
        branch=new,
        value_start=start.value,
        epsilon=eps,
        splits=splits,
        value_pd_fit=fit,
    )


def _check(
    branch: Branch,
    bifurcation: Bifurcation,
    epsilons: Sequence[float],
    overshoot: float,
    min_split: float,
) -> None:
    """The argument checks of :func:`switch_period_doubling`."""
    if bifurcation.kind != "period_doubling":
        raise ValueError(
            "bifurcation must be a 'period_doubling' label "
            f"(got kind={bifurcation.kind!r})."
        )
    if not 0 < bifurcation.index < len(branch.points):
        raise ValueError(
            f"bifurcation index={bifurcation.index} is not between two points of "
            f"the branch ({len(branch.points)} points)."
        )
    eps = tuple(epsilons)
    if not eps or not all(isinstance(e, float | int) and e > 0.0 for e in eps):
        raise ValueError(f"epsilons must be positive numbers (got epsilons={eps!r}).")
    if not 0.0 < overshoot <= 2.0:
        raise ValueError(f"overshoot must be in (0, 2] (got overshoot={overshoot!r}).")
    if not min_split > 0.0:
        raise ValueError(f"min_split must be > 0 (got min_split={min_split!r}).")


def _offset(near: BranchPoint, v_pd: float, overshoot: float) -> float:
    """δ with max(−μ) − 1 ≈ ±``overshoot`` at λ_PD + δ: the test function
    taken linear between λ_PD (0) and the bracketing point ``near``."""
    gap = abs(near.value - v_pd)
    f = _pd_test(near.orbit)
    if not math.isfinite(f) or f == 0.0:
        return 0.5 * gap
    return min(gap, gap * overshoot / abs(f))


def _solve(
    branch: Branch,
    value: float,
    guess: PeriodicOrbit,
    settings: tuple[SolverOptions, OrbitOptions],
) -> tuple[PeriodicOrbit, BranchPoint | None]:
    """The orbit at λ = ``value`` from ``guess``, and its branch point."""
    opts, oo = settings
    f, p = set_parameter(branch.flag, branch.pairs, branch.param, value)
    orb = periodic_orbit(f, p, guess, opts, oo)
    if not orb.converged:
        return orb, None
    growth = leading_mode(f, p).growth_rate
    return orb, BranchPoint(value=value, orbit=orb, dlambda_ds=1.0, growth_rate=growth)


def _doubled_guess(orb: PeriodicOrbit, eps: float, v: FloatArray) -> PeriodicOrbit:
    """x₁ + ε v as a multiplicity-2 guess of period 2T."""
    x = orb.x0.copy()
    x[orb.active] += eps * v
    return PeriodicOrbit.from_state(
        orb.system, x, 2.0 * orb.period, 2 * orb.multiplicity, orb.discrete.copy()
    )


def _flip_vector(orb: PeriodicOrbit) -> tuple[complex, FloatArray]:
    """The multiplier nearest −1 and its unit real eigenvector (active unknowns)."""
    w, vecs = np.linalg.eig(orb.monodromy)
    k = int(np.argmin(np.abs(w + 1.0)))
    v = np.real(vecs[:, k])
    return complex(w[k]), v / np.linalg.norm(v)


def _first_period_two(
    branch: Branch,
    v1: float,
    orb_pd: PeriodicOrbit,
    epsilons: Sequence[float],
    min_split: float,
    settings: tuple[SolverOptions, OrbitOptions],
) -> tuple[tuple[BranchPoint, float, float] | None, str]:
    """Step 3 at λ₁ = ``v1``: (first period-2T point, its ε, its split) or
    None, and what happened."""
    opts, oo = settings
    orb1, _ = _solve(branch, v1, orb_pd, settings)
    if not orb1.converged:
        return None, f"no period-T orbit at {branch.param}={v1:g}: {orb1.message}"
    mu1, v = _flip_vector(orb1)
    # a failing guess runs to max_iter on the doubled map: keep that short
    scan = (opts, dataclasses.replace(oo, max_iter=min(oo.max_iter, 12)))
    best = 0.0
    for e in sorted(epsilons):
        for eps in (e, -e):
            orb2, pt = _solve(branch, v1, _doubled_guess(orb1, eps, v), scan)
            if pt is None or not 1.6 * orb1.period < orb2.period < 2.4 * orb1.period:
                continue
            split = half_period_split(orb2)
            best = max(best, split)
            if split > min_split:
                return (pt, eps, split), ""
    return None, (
        f"at {branch.param}={v1:g} (multiplier {mu1.real:.4f}) no guess x1 + eps v, "
        f"eps = +-{', +-'.join(f'{e:g}' for e in sorted(epsilons))}, converged to a "
        f"period-2T orbit (largest split {best:.2e} <= min_split {min_split:g}); "
        "the doubling may be subcritical (try stop on the other side) or "
        "non-smooth (docs/orbits.md §5.1)"
    )


def _approach(
    branch: Branch,
    start: BranchPoint,
    where: tuple[float, float, float],
    fracs: Sequence[float],
    min_split: float,
    settings: tuple[SolverOptions, OrbitOptions],
) -> list[tuple[BranchPoint, float]]:
    """Step 4: the period-2T orbits at λ_PD + side·δ·frac (``where`` =
    (λ_PD, δ, side)) for each of ``fracs`` (default (0.6, 0.35, 0.15)), each
    from the previous, ordered from λ_PD outwards; stops at the first that
    fails or falls back onto the period-T orbit."""
    v_pd, delta, side = where
    out: list[tuple[BranchPoint, float]] = []
    guess = start.orbit
    for frac in sorted(fracs, reverse=True):
        orb, pt = _solve(branch, v_pd + side * frac * delta, guess, settings)
        if pt is None:
            break
        split = half_period_split(orb)
        if split <= min_split:
            break
        out.append((pt, split))
        guess = orb
    return out[::-1]


def _forward(
    branch: Branch,
    start: BranchPoint,
    stop: float,
    min_split: float,
    settings: tuple[SolverOptions, ContinuationOptions, OrbitOptions],
) -> tuple[list[tuple[BranchPoint, float]], Branch]:
    """Step 5: the continuation from λ₁ to ``stop`` (its first point, the
    start itself, left out), cut at the first point whose split falls below
    ``min_split``; and the continuation's Branch (status, labels)."""
    opts, co, oo = settings
    f, p = set_parameter(branch.flag, branch.pairs, branch.param, start.value)
    if abs(stop - start.value) <= 1e-9 * max(1.0, abs(stop)):
        empty = Branch(
            param=branch.param,
            method=co.method,
            points=(start,),
            bifurcations=(),
            status="done",
            message="one point",
            flag=f,
            pairs=p,
        )
        return [], empty
    rest = continue_orbits(
        f, p, branch.param, start.value, stop, guess=start.orbit, options=opts,
        continuation=co, orbit_options=oo,
    )  # fmt: skip
    out: list[tuple[BranchPoint, float]] = []
    for pt in rest.points[1:]:  # the first re-solves the start
        split = half_period_split(pt.orbit)
        if split <= min_split:
            rest = dataclasses.replace(
                rest,
                status="collapsed",
                message=(
                    f"the period-2T orbit fell back onto the period-T one at "
                    f"{branch.param}={pt.value:g} (split {split:.1e})"
                ),
            )
            break
        out.append((pt, split))
    return out, rest


def _labels(
    branch: Branch,
    pd: tuple[float, complex],
    points: Sequence[BranchPoint],
    shift: int,
    rest: Branch,
    n_forward: int,
) -> tuple[Bifurcation, ...]:
    """The switched branch's labels: the doubling ``pd`` = (λ_PD, μ) at index
    0, those between the ``shift`` points followed back and the start, and
    the continuation ``rest``'s (shifted; ``n_forward`` of its points kept)."""
    v_pd, mu_pd = pd
    return (
        Bifurcation(
            kind="period_doubling",
            value=v_pd,
            index=0,
            detail=f"switched from {branch.label!r} (multiplier {mu_pd.real:.4f})",
        ),
        # the labels between the points followed back towards λ_PD and the
        # start (the continuation labels only its own steps): the
        # Neimark–Sacker crossing of the period-2T orbit next to the unforced
        # flag's doubling lies there (docs/orbits.md §5.5)
        *(
            x
            for i in range(1, shift + 1)
            for x in _detect(points[i - 1], points[i], i, _midpoint)
        ),
        # label k lies between the continuation's points k − 1 and k, its
        # point 0 being the start: kept while point k is (k ≤ n_forward)
        *(
            dataclasses.replace(x, index=x.index + shift)
            for x in rest.bifurcations
            if x.index <= n_forward
        ),
    )


def _midpoint(a: float, b: float) -> float:
    """The Hopf locator of the labels between switched points: the rest
    state's growth rate does not change sign between period-2T orbits
    (they flutter), so it is never called there in practice."""
    return 0.5 * (a + b)


def _fit_root(points: Sequence[BranchPoint], splits: Sequence[float]) -> float:
    """λ_fit of split² = c (λ − λ_fit) (least squares), NaN with < 2 points."""
    if len(points) < 2:
        return math.nan
    lam = np.array([p.value for p in points])
    s2 = np.asarray(splits) ** 2
    c, d = np.polyfit(lam, s2, 1)
    return float(-d / c) if c != 0.0 else math.nan


def _pd_test(orb: PeriodicOrbit) -> float:
    """max(−μ) − 1 over the real negative non-trivial multipliers (NaN if none)."""
    mu = orb.floquet
    if mu.size == 0:
        return math.nan
    k = int(np.argmin(np.abs(mu - 1.0)))
    others = np.delete(mu, k)
    real = np.abs(others.imag) <= 1e-9 * np.maximum(np.abs(others), 1.0)
    negs = others[real & (others.real < 0.0)]
    return float(np.max(-negs.real) - 1.0) if negs.size else math.nan


def _flip_det(orb: PeriodicOrbit) -> float:
    """det(Φ + I): changes sign exactly where a real multiplier crosses −1,
    and stays continuous where a complex pair near −1 turns real (a pair
    contributes |μ + 1|² > 0), unlike max(−μ) − 1 (NaN while the pair is
    complex)."""
    phi = orb.monodromy
    if phi.size == 0 or not np.all(np.isfinite(phi)):
        return math.nan
    return float(np.linalg.det(phi + np.eye(phi.shape[0])))


def _locate(
    branch: Branch,
    a: BranchPoint,
    b: BranchPoint,
    guess: float,
    opts: SolverOptions,
    oo: OrbitOptions,
    tol: float = 2e-3,
    max_iter: int = 10,
) -> tuple[float, PeriodicOrbit]:
    """λ_PD refined by regula falsi (Illinois) on det(Φ + I) between the
    bracketing points, to |μ + 1| < ``tol`` for the real multiplier nearest
    −1: the label's linear estimate is poor where the multiplier varies
    steeply (measured: μ = −0.76 at the label's value on the SSHI α = 0.5,
    N = 6 branch) or where a complex pair near −1 turns real just before the
    crossing (μ = −0.967 ± 0.035i at the label's value on the unforced flag
    at N = 6, docs/orbits.md §5.5), and the switch needs μ = −1 closely.
    Returns (λ_PD, the period-T orbit there)."""
    va, vb = a.value, b.value
    fa, fb = _flip_det(a.orbit), _flip_det(b.orbit)
    near = a if abs(va - guess) <= abs(vb - guess) else b
    v = guess
    orb = near.orbit
    bracket = math.isfinite(fa) and math.isfinite(fb) and fa * fb < 0.0
    side = 0
    for it in range(max_iter):
        orb, _ = _solve(branch, v, orb, (opts, oo))
        if not orb.converged:
            return v, orb
        fv = _flip_det(orb)
        if not bracket or not math.isfinite(fv) or it == max_iter - 1:
            break
        if abs(_pd_test(orb)) < tol or fv == 0.0:
            break
        if (fv < 0.0) == (fa < 0.0):
            va, fa = v, fv
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            vb, fb = v, fv
            if side == 1:
                fa *= 0.5
            side = 1
        v = va + (vb - va) * fa / (fa - fb)
    return v, orb


def _failure(status: str, why: str, v_pd: float, mu: complex) -> SwitchResult:
    return SwitchResult(
        status=status,
        message=why,
        value_pd=v_pd,
        multiplier=mu,
        split=0.0,
        branch=None,
    )
