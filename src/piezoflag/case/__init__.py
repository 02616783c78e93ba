"""A case: the flag, its electrode pairs and the solver options, from TOML or SI.

:mod:`.toml` reads case files; :mod:`.device` converts an SI device to the
non-dimensional groups.
"""

from piezoflag.case.toml import PAPER_FLAG as PAPER_FLAG
from piezoflag.case.toml import Case as Case
from piezoflag.case.toml import load_case as load_case
from piezoflag.case.toml import parse_case as parse_case

__all__ = ["PAPER_FLAG", "Case", "load_case", "parse_case"]
