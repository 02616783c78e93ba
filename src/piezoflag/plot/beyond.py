"""Figures beyond the paper: which circuit wins (:mod:`piezoflag.paper.beyond`),
where the cubic model holds (:mod:`piezoflag.paper.validity`) and the
periodic-orbit branches (:mod:`piezoflag.paper.bifurcation`)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from piezoflag.plot.bifurcation import draw_branch
from piezoflag.plot.style import (
    OKABE_ITO,
    PAGE_WIDTH,
    add_footer,
    legend_below,
    new_axes,
    style_context,
)

__all__ = ["plot_bifurcation", "plot_circuits", "plot_validity"]

#: Okabe–Ito colour-blind-safe palette, with a marker and line style per
#: circuit so that the curves stay distinct in greyscale (no yellow: too
#: faint on white; rl-series is dark grey, dash-dotted).
CIRCUIT_STYLE = {
    "standard": (OKABE_ITO["black"], "o", "-"),
    "sshi": (OKABE_ITO["blue"], "s", "-"),
    "sshi-rlc": (OKABE_ITO["sky"], "D", "--"),
    "standard-dc": (OKABE_ITO["grey"], "v", "-"),
    "sshi-dc": (OKABE_ITO["green"], "^", "-"),
    "sshi-series": (OKABE_ITO["orange"], "<", "-"),
    "sece": (OKABE_ITO["vermillion"], "*", "-"),
    "rl-parallel": (OKABE_ITO["purple"], "P", "-"),
    "rl-series": ("#555555", "X", "-."),
}


def plot_circuits(ds: Any, *, fig: Any = None, axes: Any = None) -> Any:
    """η at the optimal load against α, one panel per electrode, every circuit.

    Solid lines and filled markers: coupled optima (hollow: outside the
    model's validity or not saturated); dashed: weak-coupling predictions
    (``pred_efficiency``).

    Parameters
    ----------
    ds : xarray.Dataset
        Dataset of :func:`piezoflag.paper.beyond.figure_circuits`:
        ``efficiency``, ``pred_efficiency``, ``valid``, ``saturated`` over
        (circuit, alpha, electrode).
    fig : matplotlib.figure.Figure, optional
        Figure to draw on; a new page-width one when both are ``None``.
    axes : sequence of matplotlib.axes.Axes, optional
        One axis per electrode.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> a = np.array([0.05, 0.2])
    >>> eta = np.ones((2, 2, 1)) * a[None, :, None] * 1e-2
    >>> ones = np.ones((2, 2, 1), bool)
    >>> ds = xr.Dataset(
    ...     {"efficiency": (("circuit", "alpha", "electrode"), eta),
    ...      "pred_efficiency": (("circuit", "alpha", "electrode"), eta),
    ...      "valid": (("circuit", "alpha", "electrode"), ones),
    ...      "saturated": (("circuit", "alpha", "electrode"), ones)},
    ...     coords={"circuit": ["standard", "sshi"], "alpha": a,
    ...             "electrode": ["full"]})
    >>> plot_circuits(ds).axes[0].get_yscale()
    'log'
    """
    from matplotlib.ticker import NullFormatter

    elecs = [str(e) for e in ds.electrode.values]
    with style_context():
        fig, arr, own = new_axes(
            fig, axes, (1, len(elecs)), (PAGE_WIDTH, 3.6), sharey=True
        )
        axs = list(arr[0])
        alpha = np.asarray(ds.alpha.values, dtype=float)
        params = json.loads(ds.attrs.get("parameters", "{}"))
        for ax, e in zip(axs, elecs, strict=True):
            for c in ds.circuit.values:
                color, marker, ls = CIRCUIT_STYLE.get(str(c), ("0.3", "o", "-"))
                d = ds.sel(circuit=c, electrode=e)
                eta = np.asarray(d.efficiency.values, dtype=float)
                good = np.asarray(d.valid.values, dtype=bool) & np.asarray(
                    d.saturated.values, dtype=bool
                )
                ax.plot(alpha, eta, ls=ls, color=color)
                ax.plot(alpha[good], eta[good], marker, color=color, ls="none")
                ax.plot(
                    alpha[~good],
                    eta[~good],
                    marker,
                    mfc="none",
                    color=color,
                    ms=6,
                    ls="none",
                )
                ax.plot(
                    alpha,
                    d.pred_efficiency.values,
                    ls=(0, (4, 2)),
                    color=color,
                    lw=0.9,
                    alpha=0.8,
                )
            ax.set_xscale("log")
            ax.set_yscale("log")
            # label the computed α only (log minor labels overlap on a short axis)
            ax.set_xticks(alpha, [f"{a:g}" for a in alpha])
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel(r"coupling $\alpha$")
            span = params.get("electrodes", {}).get(e)
            where = f" [{span[0]:.3f}, {span[1]:.3f}]" if span else ""
            ax.set_title(f"{e} electrode{where}")
            ax.grid(True, which="both", lw=0.3, alpha=0.5)
        axs[0].set_ylabel(r"$\eta_{\max}$ (optimal load)")
        _circuit_legend(fig, axs, [str(c) for c in ds.circuit.values])
        if own:
            add_footer(fig, ds)
    return fig


def _circuit_legend(fig: Any, axs: list[Any], circuits: list[str]) -> None:
    """One legend for all panels (the circuits are the same): line and marker
    per circuit, and the prediction's dashes; below the panels when the
    figure has a constrained layout, else in the last panel's lower right."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=col, marker=mk, ls=ls, label=c)
        for c in circuits
        for col, mk, ls in [CIRCUIT_STYLE.get(c, ("0.3", "o", "-"))]
    ]
    handles.append(
        Line2D([], [], ls=(0, (4, 2)), color="0.3", label="weak-coupling prediction")
    )
    if isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine):
        fig.legend(handles=handles, loc="outside lower center", ncol=5)
    else:
        axs[-1].legend(handles=handles, loc="lower right", ncol=2, fontsize=6.5)


def plot_validity(ds: Any, *, fig: Any = None, axes: Any = None) -> Any:
    """The validity map of :func:`piezoflag.paper.validity.validity_map`:
    ``|A_cubic/A_full − 1|`` and ``|η_cubic/η_full − 1|`` over (U* − U*_c, α), in
    log colour, with the 1 %, 5 % and 20 % contours (docs/full_model.md §7).

    Parameters
    ----------
    ds : xarray.Dataset
        The validity-map dataset: ``rel_amplitude``, ``rel_efficiency`` over
        (alpha, du).
    fig : matplotlib.figure.Figure, optional
        Figure to draw on; a new page-width one when both are ``None``.
    axes : sequence of 2 matplotlib.axes.Axes, optional
        Amplitude and efficiency panels.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> z = np.array([[0.002, 0.03], [0.01, 0.3]])
    >>> ds = xr.Dataset(
    ...     {"rel_amplitude": (("alpha", "du"), z),
    ...      "rel_efficiency": (("alpha", "du"), 2 * z)},
    ...     coords={"alpha": [0.0, 0.1], "du": [0.5, 2.0]})
    >>> len(plot_validity(ds).axes)  # two panels and the colour bar
    3
    """
    from matplotlib.colors import LogNorm

    with style_context():
        fig, arr, own = new_axes(fig, axes, (1, 2), (PAGE_WIDTH, 3.4), sharey=True)
        axs = list(arr[0])
        du = ds.du.values
        al = ds.alpha.values
        levels = (0.01, 0.05, 0.2)
        norm = LogNorm(vmin=1e-3, vmax=1.0)
        mesh = None
        for ax, var, title in (
            (axs[0], "rel_amplitude", "amplitude: |A_cubic/A_full - 1|"),
            (axs[1], "rel_efficiency", "efficiency: |eta_cubic/eta_full - 1|"),
        ):
            z = np.abs(ds[var].values)
            zc = np.clip(np.where(np.isfinite(z), z, np.nan), 1e-3, 1.0)
            mesh = ax.pcolormesh(
                du, al, zc, norm=norm, cmap="cividis", shading="nearest"
            )
            ok = np.isfinite(z)
            if ok.sum() >= 4 and len(du) > 1 and len(al) > 1:
                cs = ax.contour(
                    du,
                    al,
                    np.where(ok, z, np.nan),
                    levels=levels,
                    colors=("w", "0.6", "k"),
                    linewidths=1.2,
                )
                ax.clabel(cs, fmt={lv: f"{lv:.0%}" for lv in levels}, fontsize=7)
            _annotate_cells(ax, du, al, z)
            ax.set_xlabel("U* - U*_c (full model)")
            ax.set_title(title)
        axs[0].set_ylabel("alpha (full-length pair, standard load)")
        if mesh is not None:
            fig.colorbar(mesh, ax=axs, label="relative difference")
        if own:
            add_footer(fig, ds)
    return fig


def _annotate_cells(ax: Any, du: Any, al: Any, z: Any) -> None:
    """Each cell's value printed on it; rows without harvesting named."""
    for i, a in enumerate(al):
        if not np.any(np.isfinite(z[i])):
            ax.annotate(
                "no harvesting (alpha = 0)",
                (float(np.mean(du)), a),
                ha="center",
                va="center",
                fontsize=7,
                color="0.4",
            )
        for j, d in enumerate(du):
            if np.isfinite(z[i, j]):
                ax.annotate(
                    f"{z[i, j]:.0%}" if z[i, j] >= 0.01 else "<1%",
                    (d, a),
                    ha="center",
                    va="center",
                    fontsize=6.5,
                    color="w" if z[i, j] < 0.05 else "k",
                )


#: One colour per case of the bifurcation diagram.
_CASE_COLORS = ("black", "blue", "vermillion", "green", "purple", "orange")


def plot_bifurcation(ds: Any, *, fig: Any = None, axes: Any = None) -> Any:
    """A and η against U* along the orbit branches of ``ds``: stable orbits
    solid, unstable dashed, each case's linear threshold U*_c dotted.

    Parameters
    ----------
    ds : xarray.Dataset
        Dataset of :func:`piezoflag.paper.bifurcation.figure_bifurcation`,
        dims (case, point): ``u_star``, ``amplitude``, ``efficiency``,
        ``stable``, and ``u_star_c`` over (case,).
    fig : matplotlib.figure.Figure, optional
        Figure to draw on; a new page-width one when both are ``None``.
    axes : sequence of 2 matplotlib.axes.Axes, optional
        The A and η panels.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> u = np.array([[14.3, 14.5, 14.7]])
    >>> ds = xr.Dataset(
    ...     {"u_star": (("case", "point"), u),
    ...      "amplitude": (("case", "point"), 0.1 * (u - 12.0)),
    ...      "efficiency": (("case", "point"), 1e-3 * (u - 12.0)),
    ...      "stable": (("case", "point"), [[True, True, False]]),
    ...      "u_star_c": ("case", [12.5])},
    ...     coords={"case": ["standard"]})
    >>> {ln.get_linestyle() for ln in plot_bifurcation(ds).axes[0].lines} >= {"-", "--"}
    True
    """
    with style_context():
        fig, arr, own = new_axes(fig, axes, (1, 2), (PAGE_WIDTH, 3.4))
        axs = list(arr[0])
        for k, case in enumerate(ds.case.values):
            d = ds.sel(case=case)
            col = OKABE_ITO[_CASE_COLORS[k % len(_CASE_COLORS)]]
            u = np.asarray(d.u_star.values, dtype=float)
            st = np.asarray(d.stable.values, dtype=float)
            # the line drawing of piezoflag continue's diagram (plot.bifurcation)
            ys = [
                np.asarray(d[v].values, dtype=float)
                for v in ("amplitude", "efficiency")
            ]
            draw_branch(axs, u, ys, st, color=col, label=str(case))
            for a in axs:
                a.axvline(float(d.u_star_c), color=col, ls=":", lw=0.8)
        axs[0].set_ylabel("amplitude A (peak-to-peak, L)")
        axs[1].set_ylabel(r"efficiency $\eta$")
        for a in axs:
            a.set_xlabel(r"$U^*$")
        axs[1].set_yscale("log")  # η = 0 without harvesting: not drawn
        axs[0].plot([], [], "k--", label="unstable orbit")
        axs[0].plot([], [], "k:", label=r"linear threshold $U^*_c$")
        legend_below(axs[0], ncol=2)
        fig.suptitle("periodic-orbit branches (shooting + pseudo-arclength)")
        if own:
            add_footer(fig, ds)
    return fig
