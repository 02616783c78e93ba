"""piezoflag: piezoelectric energy-harvesting flags with standard and SSHI circuits.

The weakly nonlinear flag model of Piñeirua, Doaré & Michelin (2015) coupled
to resistive and SSHI output circuits, as in Piñeirua, Michelin, Vasic &
Doaré, "Synchronized switch harvesting applied to piezoelectric flags" (2016).
This module is the only public surface; everything else is internal.
"""

from ._version import __version__ as __version__
from .case import PAPER_FLAG as PAPER_FLAG
from .case import Case as Case
from .case import load_case as load_case
from .case import parse_case as parse_case
from .circuits import SampledMotion as SampledMotion
from .circuits import SineMotion as SineMotion
from .circuits import p_sshi as p_sshi
from .circuits import p_standard as p_standard
from .circuits import sshi_max_power_ratio as sshi_max_power_ratio
from .circuits import sshi_optimum as sshi_optimum
from .circuits import sshi_power_ratio as sshi_power_ratio
from .claims import Claim as Claim
from .claims import evaluate_claims as evaluate_claims
from .electrode import ElectrodeOptimum as ElectrodeOptimum
from .electrode import ElectrodePrediction as ElectrodePrediction
from .electrode import optimize_electrode as optimize_electrode
from .electrode import predict_electrode as predict_electrode
from .errors import IntegrationError as IntegrationError
from .errors import PiezoflagError as PiezoflagError
from .figures import FIGURES as FIGURES
from .figures import load_figure_data as load_figure_data
from .figures import make_figure as make_figure
from .galerkin import GalerkinBasis as GalerkinBasis
from .galerkin import build_basis as build_basis
from .integrate import Solution as Solution
from .integrate import Status as Status
from .integrate import simulate as simulate
from .limit_cycle import CONVENTIONS as CONVENTIONS
from .limit_cycle import LimitCycle as LimitCycle
from .limit_cycle import analyse as analyse
from .limit_cycle import limit_cycle as limit_cycle
from .modes import clamped_free_roots as clamped_free_roots
from .modes import mode_shapes as mode_shapes
from .params import ElectrodePair as ElectrodePair
from .params import FlagParams as FlagParams
from .params import SolverOptions as SolverOptions
from .params import SSHICircuit as SSHICircuit
from .params import SSHIRLCCircuit as SSHIRLCCircuit
from .params import StandardCircuit as StandardCircuit
from .params import inversion_from_q_i as inversion_from_q_i
from .params import q_i_from_inversion as q_i_from_inversion
from .prescribed import PrescribedResult as PrescribedResult
from .prescribed import simulate_prescribed as simulate_prescribed
from .report import reproduce as reproduce
from .stability import LinearMode as LinearMode
from .stability import StabilityThreshold as StabilityThreshold
from .stability import critical_velocity as critical_velocity
from .stability import eigenvalues as eigenvalues
from .stability import leading_mode as leading_mode
from .sweep import OptimumResult as OptimumResult
from .sweep import open_store as open_store
from .sweep import optimize as optimize
from .sweep import sweep as sweep
from .system import FlagSystem as FlagSystem
from .units import TABLE2 as TABLE2
from .units import Device as Device
from .units import to_si as to_si

__all__ = [
    "CONVENTIONS",
    "FIGURES",
    "PAPER_FLAG",
    "TABLE2",
    "Case",
    "Claim",
    "Device",
    "ElectrodeOptimum",
    "ElectrodePair",
    "ElectrodePrediction",
    "FlagParams",
    "FlagSystem",
    "GalerkinBasis",
    "IntegrationError",
    "LimitCycle",
    "LinearMode",
    "OptimumResult",
    "PiezoflagError",
    "PrescribedResult",
    "SSHICircuit",
    "SSHIRLCCircuit",
    "SampledMotion",
    "SineMotion",
    "Solution",
    "SolverOptions",
    "StabilityThreshold",
    "StandardCircuit",
    "Status",
    "__version__",
    "analyse",
    "build_basis",
    "clamped_free_roots",
    "critical_velocity",
    "eigenvalues",
    "evaluate_claims",
    "inversion_from_q_i",
    "leading_mode",
    "limit_cycle",
    "load_case",
    "load_figure_data",
    "make_figure",
    "mode_shapes",
    "open_store",
    "optimize",
    "optimize_electrode",
    "p_sshi",
    "p_standard",
    "parse_case",
    "predict_electrode",
    "q_i_from_inversion",
    "reproduce",
    "simulate",
    "simulate_prescribed",
    "sshi_max_power_ratio",
    "sshi_optimum",
    "sshi_power_ratio",
    "sweep",
    "to_si",
]
