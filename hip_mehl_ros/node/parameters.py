"""The node's parameters: what it declares, their defaults, and what each must be.

The node declares every solver parameter (:class:`solver.Parameters`, Table 1's defaults but
for the cavitation condition, the grid and the time step of :data:`DEFAULT_SETTING`) and its
own (:data:`NODE_DEFAULTS`).
:data:`READ_ONLY` ones are fixed for the node's life; :func:`check` gives the reason a new
value of one of the node's own is refused; :func:`descriptor` is what ``ros2 param
describe`` shows of each (with the range of those in :data:`NODE_RANGES`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import fields
from typing import TYPE_CHECKING, Any

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node.live_view import VIEW_FIELDS
from solver import Parameters, settings
from solver.parameters import field_docs

if TYPE_CHECKING:  # rclpy is imported where a node is declared
    from rcl_interfaces.msg import ParameterDescriptor
    from rclpy.node import Node

READ_ONLY = (
    'n_theta',
    'n_phi',
    'grid_grading',
    'band_theta_lo',
    'band_theta_hi',
    'band_phi_lo',
    'band_phi_hi',
    'start',
    'cavitation',
    'qos_depth',
    'wrench_topic',
    'twist_topic',
    'checkpoint',
    'foxglove_port',
    'pressure_image',
    'solver_process',
)
"""Parameters fixed for the node's life (the grid, the start and the cavitation condition
the state is made of, the subscriptions, the views)."""
SOLVER_FIELDS = tuple(f.name for f in fields(Parameters))
NODE_DEFAULTS: dict[str, Any] = {
    'wrench_topic': '/hip/wrench',
    'twist_topic': '/hip/twist',
    'qos_depth': 1000,
    'sync_tolerance': 0.0,
    'first_dt': 1.1 / 70,
    'cycle_period': 1.1,
    'max_backlog': 100_000,
    'max_dt': 0.25,
    'checkpoint': '',
    'checkpoint_every': 70,
    'checkpoint_keep': 0,
    'input_frame': 'hip',
    'max_load': 20000.0,
    'rest_omega': 0.05,
    'rest_duration': 2.0,
    'foxglove_port': -1,
    'pressure_image': False,
    'view_field': 'pressure',
    'solver_process': False,
}
"""The node's own parameters: topics, QoS depth, pairing tolerance (s), dt of the first
sample (s), the gait period used for the annual wear projection (s), the most paired
samples that may wait for the solver, the longest gap between samples (s) still taken
as one time step (a longer one is a dropout: the step after it uses ``first_dt``), the
checkpoint file (empty: none) with the number of steps between its writes and of older ones
kept beside it (``FILE.1`` the newest of them), the frame_id the
inputs must carry, and the largest load magnitude taken (N; about 8 times a heavy person's
weight, above the hip's in-vivo peaks of 2.5-9 times body weight): a sample beyond it is
answered with an error and leaves the state alone; and what is a rest for the walking
projection on ``/mehl/wear`` (:class:`~hip_mehl_ros.node.projection.WalkingProjection`): |omega|
below ``rest_omega`` rad/s for at least ``rest_duration`` s; the live view: a Foxglove
WebSocket on 127.0.0.1 at ``foxglove_port`` (-1: none, 0: any free port;
:mod:`hip_mehl_ros.node.live_view`) and ``pressure_image``, the ``sensor_msgs/Image`` preview on
``/mehl/pressure_image``; neither costs anything unless asked for; and ``solver_process``:
the solver in a child process of its own (:mod:`hip_mehl_ros.node.solver_process`; ``hip-mehl
node`` and ``hip-mehl replay`` turn it on) instead of a thread of the node's, so that the
callbacks never wait for the solver's hold of the interpreter lock."""


def _seconds(value: Any) -> bool:
    return isinstance(value, float) and math.isfinite(value) and value >= 0


def _count(value: Any) -> bool:
    return isinstance(value, int) and value >= 1


NODE_CHECKS: dict[str, tuple[Callable[[Any], bool], str]] = {
    'sync_tolerance': (_seconds, 'a non-negative number of seconds'),
    'first_dt': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'max_dt': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'cycle_period': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'max_backlog': (_count, 'a positive number of samples'),
    'checkpoint_every': (_count, 'a positive number of samples'),
    'checkpoint_keep': (
        lambda v: isinstance(v, int) and 0 <= v <= 100,
        'a number of older checkpoints from 0 to 100',
    ),
    'max_load': (lambda v: _seconds(v) and v > 0, 'a positive force in newtons'),
    'rest_omega': (lambda v: _seconds(v) and v > 0, 'a positive angular speed in rad/s'),
    'rest_duration': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'view_field': (
        lambda v: v in VIEW_FIELDS,
        "pressure, film, wear or fraction (what colours the live view's cup)",
    ),
    'foxglove_port': (
        lambda v: isinstance(v, int) and -1 <= v <= 65535,
        '-1 (off), 0 (any free port) or a port number',
    ),
    'input_frame': (lambda v: isinstance(v, str) and bool(v), 'a non-empty frame_id'),
}
"""What each checked node parameter must be: (test, description for the reason)."""
NODE_RANGES: dict[str, tuple[float, float] | tuple[int, int]] = {
    'first_dt': (0.0, math.inf),
    'cycle_period': (0.0, math.inf),
    'rest_omega': (0.0, math.inf),
    'rest_duration': (0.0, math.inf),
    'foxglove_port': (-1, 65535),
}
"""The bounds of :data:`NODE_CHECKS` that the parameters' descriptors carry, as
``FloatingPointRange`` or ``IntegerRange`` (closed: where the check wants a positive
number, 0 is in the range and the check refuses it). rclpy refuses a value outside the
range before the node's check, with its own reason (``Parameter first_dt out of range
...``); at start the node gives its own all the same (:func:`declare`). The other checked
parameters (``sync_tolerance``, ``max_dt``, ``max_backlog``, ``checkpoint_every``,
``checkpoint_keep``, ``max_load``) have no range, so that a value refused at run time gets
the node's reason (``max_dt = 0.0: must be a positive number of seconds``); nor have the
solver's, which :class:`solver.Parameters` checks."""
NODE_DESCRIPTIONS: dict[str, str] = {
    'wrench_topic': 'Topic of the hip wrench (geometry_msgs/WrenchStamped, N, frame input_frame).',
    'twist_topic': 'Topic of the hip twist (geometry_msgs/TwistStamped, rad/s).',
    'qos_depth': 'Depth of the reliable QoS history of the subscriptions and publishers.',
    'sync_tolerance': 'Largest stamp difference of a wrench and a twist paired (s; 0: exact).',
    'first_dt': 'Time step of the first sample and of the sample after a dropout (s).',
    'cycle_period': 'Gait period of the annual-rate projection on /mehl/wear (s).',
    'max_backlog': 'Most paired samples that may wait for the solver; past it a sample is '
    'answered with an error (it stays in the recording).',
    'max_dt': 'Longest gap between samples taken as one time step (s); longer is a dropout.',
    'checkpoint': 'Checkpoint file of the whole state (empty: none); resumed when it exists.',
    'checkpoint_every': 'Steps between checkpoint writes.',
    'checkpoint_keep': 'Older checkpoints kept beside it as FILE.1 (the last) ... FILE.k, so '
    'that a recording killed hard can be resumed from one it holds whole.',
    'input_frame': 'The frame_id the inputs must carry.',
    'max_load': 'Largest load magnitude taken (N); a sample beyond it is answered with an error.',
    'rest_omega': 'Angular speed below which the head rests, for the walking projection (rad/s).',
    'rest_duration': 'Shortest stillness counted as a rest (s).',
    'foxglove_port': 'Port of the live view on 127.0.0.1 (-1: none, 0: any free port).',
    'pressure_image': 'Publish the pressure field as sensor_msgs/Image on /mehl/pressure_image.',
    'view_field': 'What colours the live view cup: pressure, film, wear or fraction.',
    'solver_process': 'Run the solver in a child process of its own.',
}
"""One line per node parameter: the description ``ros2 param describe`` shows."""
DEFAULT_SETTING: dict[str, Any] = settings.DEFAULT
"""The node's default setting: the product's (:data:`solver.settings.DEFAULT`)."""
DECLARED: dict[str, Any] = {**Parameters().to_dict(), **DEFAULT_SETTING, **NODE_DEFAULTS}
"""Every parameter the node declares, with its default (which fixes its type)."""


def unknown_parameter(
    name: str, known: list[str] | None = None, what: str = 'node or solver'
) -> str:
    """The reason a parameter ``name`` is refused: not one the node declares (or of
    ``known``, a ``what`` parameter), with the closest names."""
    return settings.unknown_name(name, sorted(DECLARED) if known is None else known, what)


def as_declared(name: str, value: Any) -> Any:
    """``value`` in the type the node declares for ``name``: an integer given for a
    floating-point parameter (``clearance=1``) becomes a float; others pass unchanged."""
    if isinstance(DECLARED.get(name), float) and type(value) is int:
        return float(value)
    return value


def describe(name: str) -> str:
    """The description of the declared parameter ``name``: a node parameter's line of
    :data:`NODE_DESCRIPTIONS`, a solver field's docstring (its default in the product's
    setting, where that differs from Table 1's), and whether it is fixed for the node's
    life."""
    text = NODE_DESCRIPTIONS.get(name) or field_docs().get(name, '')
    text = re.sub(r':\w+:`~?([^`]+)`', r'\1', text).replace('``', '')
    if name in DEFAULT_SETTING and name in SOLVER_FIELDS:
        text += f' Default here: {DEFAULT_SETTING[name]!r} (the product setting).'
    if name in READ_ONLY:
        text += " Read-only: fixed for the node's life."
    return text


def descriptor(name: str) -> ParameterDescriptor:
    """The descriptor the node declares ``name`` with: its :func:`describe` text, whether it
    is read-only, and its range when :data:`NODE_RANGES` has one (step 0 for a float, 1 for
    an integer: any value between the bounds)."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    d = ParameterDescriptor(description=describe(name), read_only=name in READ_ONLY)
    bounds = NODE_RANGES.get(name)
    if bounds is not None and isinstance(DECLARED[name], float):
        lo, hi = (float(x) for x in bounds)
        d.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
    elif bounds is not None:
        lo_i, hi_i = (int(x) for x in bounds)
        d.integer_range = [IntegerRange(from_value=lo_i, to_value=hi_i, step=1)]
    return d


def check(changes: dict[str, Any]) -> str | None:
    """The reason the first value of ``changes`` that :data:`NODE_CHECKS` refuses is
    refused (``name = value: must be ...``); None when all pass."""
    for name, value in changes.items():
        rule = NODE_CHECKS.get(name)
        if rule is not None and not rule[0](value):
            return f'{name} = {value!r}: must be {rule[1]}'
    return None


def declare(node: Node) -> None:
    """Declare every parameter of :data:`DECLARED` on ``node`` (before it takes callbacks)
    with its :func:`descriptor` and check the node's own.

    Raises
    ------
    HipMehlError
        An override names a parameter the node does not declare (rclpy would drop it without
        a word, and a mistyped name would run with the default; the node is destroyed), or
        one of the node's own is out of its range (also one of :data:`NODE_RANGES`, which
        rclpy would refuse with an exception of its own: the reason is :func:`check`'s).
    """
    from rclpy.exceptions import InvalidParameterValueException
    from rclpy.node import Node

    given = getattr(node, '_parameter_overrides', {}) or {}
    unknown = sorted(k for k in given if k not in DECLARED and k != 'use_sim_time')
    if unknown:
        msg = f'invalid node parameters: {unknown_parameter(unknown[0])}'
        Node.destroy_node(node)
        raise HipMehlError(msg)
    outside: dict[str, Any] = {}
    for key, value in DECLARED.items():
        try:
            node.declare_parameter(key, value, descriptor(key))
        except InvalidParameterValueException:
            if key not in NODE_RANGES:
                raise
            # an override outside the range: declared at the default, refused below
            outside[key] = given[key].value
            node.declare_parameter(key, value, descriptor(key), ignore_override=True)
    values = {k: node.get_parameter(k).value for k in NODE_DEFAULTS}
    reason = check({**values, **outside})
    assert reason is not None or not outside, f'{outside}: outside the range, passes check'
    if reason is not None:
        msg = f'invalid node parameters: {reason}'
        raise HipMehlError(msg)
