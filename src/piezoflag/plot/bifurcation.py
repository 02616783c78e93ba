"""Bifurcation diagrams of branches of periodic orbits (docs/orbits.md §3).

:func:`branch_diagram` draws one branch store of ``piezoflag continue``
(:func:`piezoflag.sweeps.branch.read_branch`: dim ``point``, the parameter as
coordinate, ``amplitude``, ``efficiency``, ``stable``; dim ``bifurcation``:
kind, located value, index of the point after it) and the branches switched
from it: A and η against the parameter, stable orbits solid and unstable
dashed, each bifurcation label marked where it was located, the linear
threshold dotted. :func:`draw_branch` is the line drawing it shares with the
paper's bifurcation figure (:func:`piezoflag.plot.plot_bifurcation`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from piezoflag.plot.style import (
    OKABE_ITO,
    PAGE_WIDTH,
    legend_below,
    new_axes,
    style_context,
)

__all__ = ["BIFURCATION_MARKS", "branch_diagram", "draw_branch", "mark_bifurcations"]

#: Short text and marker of each bifurcation label of the continuation
#: (docs/orbits.md table (3.3)); AUTO's abbreviations where it has one.
BIFURCATION_MARKS: dict[str, tuple[str, str]] = {
    "hopf": ("H", "o"),
    "fold": ("LP", "s"),
    "period_doubling": ("PD", "D"),
    "neimark_sacker": ("NS", "^"),
    "branch_point": ("BP", "v"),
    "grazing": ("G", "X"),
    "stall": ("stall", "P"),
}

#: How the parameters are written on the axis.
_SYMBOLS = {
    "u_star": r"$U^*$",
    "m_star": r"$M^*$",
    "h_star": r"$H^*$",
    "c_d": r"$C_d$",
    "alpha": r"$\alpha$",
    "beta": r"$\beta$",
    "q_i": r"$Q_i$",
    "gamma": r"$\Gamma$",
    "omega_0": r"$\omega_0$",
}


def draw_branch(
    axes: Sequence[Any],
    x: Any,
    ys: Sequence[Any],
    stable: Any,
    *,
    color: str,
    label: str | None = None,
    lw: float = 1.4,
) -> None:
    """Draw one branch on each axis of ``axes`` (one curve ``ys[k]`` each):
    solid where the orbit is stable, dashed where not.

    A segment between two stable points is solid; a segment with an unstable
    end is dashed, so the curve runs on unbroken where the stability changes
    (the crossing itself is marked by its bifurcation label).

    Parameters
    ----------
    axes
        Matplotlib axes, one per curve.
    x : array_like, shape (n_points,)
        The parameter.
    ys : sequence of array_like, shape (n_points,)
        One quantity per axis (NaN: not drawn).
    stable : array_like, shape (n_points,)
        True (or 1.0) for a stable orbit.
    color, label, lw
        Line colour, legend label (on the stable curve of the first axis, or
        on the unstable one where no point is stable) and width.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().subplots()
    >>> draw_branch([ax], [1, 2, 3], [[0.1, 0.2, 0.3]], [1, 1, 0], color="k")
    >>> [ln.get_linestyle() for ln in ax.lines]
    ['-', '--']
    """
    u = np.asarray(x, dtype=float)
    st = np.asarray(stable, dtype=float)
    has_stable = bool(np.any(st == 1.0))
    for k, (ax, y_in) in enumerate(zip(axes, ys, strict=True)):
        y = np.asarray(y_in, dtype=float)
        good = np.isfinite(u) & np.isfinite(y)
        unst = st != 1.0
        # the dashed curve reaches to the neighbouring stable points, so that
        # the branch is drawn unbroken through a change of stability
        near = unst.copy()
        near[1:] |= unst[:-1]
        near[:-1] |= unst[1:]
        for seg, style, is_stable in (
            (good & ~unst, "-", True),
            (good & near, "--", False),
        ):
            if not (seg & (~unst if is_stable else unst)).any():
                continue
            first = k == 0 and (is_stable or not has_stable)
            ax.plot(
                u,
                np.where(seg, y, np.nan),
                style,
                color=color,
                lw=lw,
                label=label if first else None,
            )


def _at(x: np.ndarray, y: np.ndarray, value: float, index: int) -> float:
    """y at the located ``value`` between points index − 1 and index
    (linear in the parameter), or at the nearest finite point."""
    if 0 < index < x.size:
        x0, x1, y0, y1 = x[index - 1], x[index], y[index - 1], y[index]
        if np.isfinite([x0, x1, y0, y1]).all():
            if x1 == x0:
                return float(0.5 * (y0 + y1))
            w = min(max((value - x0) / (x1 - x0), 0.0), 1.0)
            return float(y0 + w * (y1 - y0))
    k = min(max(index, 0), x.size - 1)
    return float(y[k]) if x.size else math.nan


def mark_bifurcations(
    axes: Sequence[Any],
    x: Any,
    ys: Sequence[Any],
    kinds: Sequence[str],
    values: Sequence[float],
    indices: Sequence[int],
    *,
    color: str = "k",
) -> list[str]:
    """Mark each bifurcation label on every axis: its marker
    (:data:`BIFURCATION_MARKS`) at the located value, on the branch
    (interpolated between the points around it), with its short text.

    A Hopf point is drawn on the rest state (A = η = 0). Returns the kinds
    marked (in order), for a legend.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().subplots()
    >>> mark_bifurcations([ax], [1.0, 2.0], [[0.1, 0.3]], ["fold"], [1.5], [1])
    ['fold']
    >>> ax.texts[0].get_text(), round(float(ax.lines[0].get_ydata()[0]), 12)
    ('LP', 0.2)
    """
    u = np.asarray(x, dtype=float)
    done: list[str] = []
    for kind, value, index in zip(kinds, values, indices, strict=True):
        text, marker = BIFURCATION_MARKS.get(str(kind), (str(kind), "*"))
        if not math.isfinite(float(value)):
            continue
        for ax, y_in in zip(axes, ys, strict=True):
            y = np.asarray(y_in, dtype=float)
            yv = 0.0 if kind == "hopf" else _at(u, y, float(value), int(index))
            if not math.isfinite(yv):
                continue
            ax.plot(
                [float(value)],
                [yv],
                marker,
                ms=5,
                mfc="w",
                mec=color,
                mew=1.1,
                ls="none",
                zorder=4,
            )
            ax.annotate(
                text,
                (float(value), yv),
                xytext=(3, 4),
                textcoords="offset points",
                fontsize=6.5,
                color=color,
            )
        done.append(str(kind))
    return done


def _title(ds: Any) -> str:
    """Circuit, coupling, load and N from the dataset's parameters."""
    try:
        params = json.loads(ds.attrs.get("parameters", "{}"))
    except ValueError:
        params = {}
    bits = []
    pairs = params.get("pairs") or []
    if pairs:
        c = pairs[0]
        kind, alpha, beta = c.get("circuit", "?"), c.get("alpha"), c.get("beta")
        if isinstance(alpha, int | float) and isinstance(beta, int | float):
            bits.append(f"{kind}, α = {alpha:g}, β = {beta:g}")
        else:
            bits.append(str(kind))
    else:
        bits.append("no harvesting")
    if "n_modes" in params:
        bits.append(f"N = {params['n_modes']}")
    bits.append(f"status {ds.attrs.get('status', '?')}")
    return "; ".join(bits)


def branch_diagram(
    ds: Any,
    *,
    fig: Any = None,
    axes: Any = None,
    switched: Sequence[Any] = (),
) -> Any:
    """A and η against the continuation parameter along a branch store:
    stable orbits solid, unstable dashed, the bifurcation labels marked, the
    linear threshold dotted, and the branches switched from it.

    Parameters
    ----------
    ds : xarray.Dataset
        A branch store (:func:`piezoflag.sweeps.branch.read_branch`): dim
        ``point`` with the parameter ``ds.attrs["param"]`` as coordinate,
        ``amplitude``, ``efficiency``, ``stable``; dim ``bifurcation`` with
        ``bifurcation_kind``, ``bifurcation_value``, ``bifurcation_point``;
        ``attrs["linear_threshold"]`` (NaN or absent: not drawn).
    fig : matplotlib.figure.Figure, optional
        Figure to draw on; a new page-width one when both are ``None``.
    axes : sequence of 2 matplotlib.axes.Axes, optional
        The A and η panels.
    switched : sequence of xarray.Dataset
        Branches switched from ``ds`` (``read_branch(store, group)``), drawn
        in other colours with their own labels.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> u = np.array([12.7, 13.5, 14.5])
    >>> ds = xr.Dataset(
    ...     {"amplitude": ("point", 0.4 * (u - 12.63)),
    ...      "efficiency": ("point", 1e-4 * (u - 12.63)),
    ...      "stable": ("point", [True, True, False]),
    ...      "bifurcation_kind": ("bifurcation", ["neimark_sacker"]),
    ...      "bifurcation_value": ("bifurcation", [14.0]),
    ...      "bifurcation_point": ("bifurcation", [2])},
    ...     coords={"u_star": ("point", u)},
    ...     attrs={"param": "u_star", "linear_threshold": 12.63, "status": "done"})
    >>> fig = branch_diagram(ds)
    >>> sorted({t.get_text() for t in fig.axes[0].texts})
    ['NS']
    """
    param = str(ds.attrs.get("param", "u_star"))
    with style_context():
        fig, arr, own = new_axes(fig, axes, (1, 2), (PAGE_WIDTH, 3.2))
        axs = list(arr[0])
        colours = [OKABE_ITO[c] for c in ("black", "blue", "vermillion", "green")]
        kinds: list[str] = []
        for k, d in enumerate([ds, *switched]):
            col = colours[k % len(colours)]
            x = np.asarray(d[param].values, dtype=float)
            ys = [
                np.asarray(d[v].values, dtype=float)
                for v in ("amplitude", "efficiency")
            ]
            # one branch: its stable curve; several: each by its name
            label = (
                str(d.attrs.get("label", "primary") or "primary")
                if switched
                else "stable orbit"
            )
            draw_branch(axs, x, ys, d["stable"].values, color=col, label=label)
            if "bifurcation_kind" in d:
                kinds += mark_bifurcations(
                    axs,
                    x,
                    ys,
                    [str(s) for s in d["bifurcation_kind"].values],
                    d["bifurcation_value"].values,
                    d["bifurcation_point"].values,
                    color=col,
                )
        symbol = _SYMBOLS.get(param, param)
        uc = float(ds.attrs.get("linear_threshold", math.nan))
        for a in axs:
            if math.isfinite(uc):
                a.axvline(uc, color="0.4", ls=":", lw=0.9)
            a.set_xlabel(symbol)
        if math.isfinite(uc):
            axs[0].plot(
                [],
                [],
                ls=":",
                color="0.4",
                label=f"linear threshold {symbol} = {uc:.4g}",
            )
        axs[0].plot([], [], "k--", label="unstable orbit")
        for kind in dict.fromkeys(kinds):
            text, marker = BIFURCATION_MARKS.get(kind, (kind, "*"))
            axs[0].plot(
                [],
                [],
                marker,
                mfc="w",
                mec="k",
                ls="none",
                label=f"{text}: {kind.replace('_', ' ')}",
            )
        axs[0].set_ylabel("amplitude A (peak-to-peak, L)")
        axs[1].set_ylabel(r"efficiency $\eta$")
        legend_below(axs[0], ncol=2)
        fig.suptitle(f"periodic-orbit branch in {symbol}: {_title(ds)}")
        if own:
            fig.text(
                0.005,
                0.005,
                f"piezoflag {ds.attrs.get('version', '?')}, "
                f"{ds.attrs.get('method', '?')} continuation, "
                f"{ds.sizes.get('point', 0)} points",
                fontsize=6,
                color="0.35",
            )
    return fig
