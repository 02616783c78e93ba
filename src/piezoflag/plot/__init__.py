"""Matplotlib figures of piezoflag's datasets (the ``plot`` extra).

Each ``plot_*`` function reads one figure's :class:`xarray.Dataset` (from
:mod:`piezoflag.paper.figures` or the figures beyond the paper), draws on the
axes it is given (``ax=`` for one panel, ``fig=``/``axes=`` for several) or on
a new :class:`matplotlib.figure.Figure`, and returns the figure. The package
style sheet (:data:`~piezoflag.plot.style.STYLE_PATH`: TrueType fonts, 8 pt
text, the Okabe–Ito colour-blind-safe palette) is applied inside the
functions only, with :func:`matplotlib.style.context`: the user's
``rcParams`` and the matplotlib backend are never changed, so the figures
show inline in Jupyter. :func:`save_figure` (or :func:`render`) writes them
in the same style; a plain ``fig.savefig`` works too, with your own
``rcParams``.

Examples
--------
>>> import matplotlib
>>> backend = matplotlib.get_backend()
>>> from piezoflag import plot
>>> matplotlib.get_backend() == backend
True
"""

from __future__ import annotations

from piezoflag.plot.animate import animate_flag
from piezoflag.plot.beyond import plot_bifurcation, plot_circuits, plot_validity
from piezoflag.plot.bifurcation import branch_diagram
from piezoflag.plot.paper import (
    plot_fig1d,
    plot_fig2,
    plot_fig3,
    plot_fig4,
    plot_fig5,
)
from piezoflag.plot.render import PLOTTERS, render
from piezoflag.plot.style import STYLE_PATH, save_figure, style_context

__all__ = [
    "PLOTTERS",
    "STYLE_PATH",
    "animate_flag",
    "branch_diagram",
    "plot_bifurcation",
    "plot_circuits",
    "plot_fig1d",
    "plot_fig2",
    "plot_fig3",
    "plot_fig4",
    "plot_fig5",
    "plot_validity",
    "render",
    "save_figure",
    "style_context",
]
