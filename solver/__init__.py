"""hip-mehl numerical core: the mixed elasto-hydrodynamic lubrication and wear model of a
UHMWPE cup on a hard femoral head (pure numpy/scipy, no ROS imports).

>>> from solver import Parameters, Solver
"""

from solver.errors import ConvergenceError, InputError, ParameterError, SolverError
from solver.frames import cup_rotation, cup_to_hip, hip_to_cup
from solver.parameters import ALGORITHMS, Parameters
from solver.solver import Solver
from solver.state import SolverState, StepResult
from solver.wear import annual_wear_rate

__all__ = [
    'ALGORITHMS',
    'ConvergenceError',
    'InputError',
    'ParameterError',
    'Parameters',
    'Solver',
    'SolverError',
    'SolverState',
    'StepResult',
    'annual_wear_rate',
    'cup_rotation',
    'cup_to_hip',
    'hip_to_cup',
]
