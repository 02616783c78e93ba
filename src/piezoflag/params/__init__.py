"""Parameters: the flag, the solver options and their validation.

Circuit parameters live with their circuits (:mod:`piezoflag.circuits`).
"""

from piezoflag.params.flag import Coupling as Coupling
from piezoflag.params.flag import FlagParams as FlagParams
from piezoflag.params.options import SolverOptions as SolverOptions
from piezoflag.params.validate import check_bool as check_bool
from piezoflag.params.validate import check_choice as check_choice
from piezoflag.params.validate import check_int as check_int

__all__ = [
    "Coupling",
    "FlagParams",
    "SolverOptions",
    "check_bool",
    "check_choice",
    "check_int",
]
