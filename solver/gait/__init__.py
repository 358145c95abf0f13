"""Gait inputs: hip load and motion from real data, ready for the solver (no ROS imports).

A :class:`GaitCycle` holds one cycle sampled for the solver: hip-frame load (N) and
angular velocity (rad/s) at each sample time, with where it came from.
"""

from solver.gait.cycle import SOURCES, cup_frame_inputs, make_cycle
from solver.gait.record import GaitCycle
from solver.gait.signals import PeriodicSignal

__all__ = ['SOURCES', 'GaitCycle', 'PeriodicSignal', 'cup_frame_inputs', 'make_cycle']
