"""Message conversion round trips at the ROS boundary."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hip_mehl_msgs.msg import PressureGrid, State, Wear
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message

from hip_mehl_ros import convert
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.recording.recorder import cdr_stamp_ns
from hip_mehl_ros.typestore import typestore
from solver import Parameters, Solver


@pytest.fixture(scope='module')
def result():
    s = Solver(Parameters(n_theta=9, n_phi=11))
    return s, s.step(load=[50.0, 900.0, 100.0], omega=[0.1, 0.2, 1.5], dt=0.01)


def test_input_samples_round_trip() -> None:
    sample = convert.Sample(
        1_234_567_890_123, np.array([1.5, 2000.0, -300.25]), np.array([0.1, -0.2, 3.0])
    )
    w, t = convert.input_messages(sample)
    assert (
        w.header.frame_id == 'hip'
        and w.header.stamp.sec == 1234
        and w.header.stamp.nanosec == 567_890_123
    )
    back = convert.sample_from_messages(w, t)
    assert back.stamp_ns == sample.stamp_ns
    assert np.array_equal(back.force, sample.force) and np.array_equal(back.omega, sample.omega)
    # the bag kind serialises to the same CDR bytes as the live kind
    store = typestore()
    bw, bt = convert.bag_input_messages(sample, store)
    assert store.serialize_cdr(bw, 'geometry_msgs/msg/WrenchStamped') == serialize_message(w)
    assert store.serialize_cdr(bt, 'geometry_msgs/msg/TwistStamped') == serialize_message(t)


def test_non_finite_input_is_named() -> None:
    w, t = convert.input_messages(convert.Sample(5, np.array([0.0, np.nan, 0.0]), np.zeros(3)))
    with pytest.raises(HipMehlError, match=r'wrench.force = \[0.0, nan, 0.0\] at stamp 5 ns'):
        convert.sample_from_messages(w, t)


def test_pressure_grid_round_trip_live_and_bag(result) -> None:
    s, r = result
    g = s.grid
    m = convert.pressure_message(42, r, g.theta, g.phi, s.parameters.cup_radius)
    fields = convert.pressure_fields(m)
    assert np.array_equal(fields['pressure'], r.pressure)
    assert np.array_equal(fields['contact_pressure'], r.contact_pressure)
    assert np.array_equal(fields['film_thickness'], r.film)
    raw = serialize_message(m)
    assert cdr_stamp_ns(raw) == 42
    # the rosbags definition (registered from the same .msg) reads the rclpy bytes
    bag: Any = typestore().deserialize_cdr(raw, 'hip_mehl_msgs/msg/PressureGrid')
    assert np.array_equal(convert.pressure_fields(bag)['film_thickness'], r.film)
    assert bag.theta_max == pytest.approx(np.pi) and bag.n_phi == 11
    assert np.array_equal(
        convert.pressure_fields(deserialize_message(raw, PressureGrid))['pressure'], r.pressure
    )


def test_the_film_fraction_rides_the_pressure_grid_when_there_is_one(result) -> None:
    """Empty under the paper's condition, the mass-conserving field (single precision)
    otherwise; rclpy's bytes read back by rosbags either way."""
    import dataclasses

    s, r = result
    g = s.grid
    rng = np.random.default_rng(2)
    jfo = dataclasses.replace(r, cavity=rng.uniform(0.0, 1.0, r.pressure.shape))
    for res, expected in ((r, None), (jfo, jfo.film_fraction)):
        raw = serialize_message(convert.pressure_message(7, res, g.theta, g.phi, 0.0141))
        for m in (
            deserialize_message(raw, PressureGrid),
            typestore().deserialize_cdr(raw, 'hip_mehl_msgs/msg/PressureGrid'),
        ):
            fields = convert.pressure_fields(m)
            assert np.array_equal(fields['film_thickness'], r.film)
            if expected is None:
                assert 'film_fraction' not in fields
            else:
                assert np.allclose(fields['film_fraction'], expected, rtol=0, atol=1e-7)


def test_a_graded_grid_carries_its_node_angles() -> None:
    s = Solver(Parameters(n_theta=9, n_phi=11, grid_grading=3.0))
    r = s.step(load=[50.0, 900.0, 100.0], omega=[0.1, 0.2, 1.5], dt=0.01)
    g = s.grid
    raw = serialize_message(convert.pressure_message(1, r, g.theta, g.phi, 0.0141))
    bag: Any = typestore().deserialize_cdr(raw, 'hip_mehl_msgs/msg/PressureGrid')
    theta, phi = convert.grid_angles(bag)
    assert np.array_equal(theta, g.theta) and np.array_equal(phi, g.phi)
    assert not np.allclose(theta, np.linspace(0.0, np.pi, 9))
    # a message of an earlier version has no angles: evenly spaced from its bounds
    old = PressureGrid()
    old.n_theta, old.n_phi = 9, 11
    old.theta_min, old.theta_max, old.phi_min, old.phi_max = 0.0, np.pi, 0.0, np.pi
    theta, phi = convert.grid_angles(old)
    assert np.allclose(theta, np.linspace(0.0, np.pi, 9)) and phi.size == 11


def test_wear_and_state_messages(result) -> None:
    _, r = result
    w = convert.wear_message(7, r, 12.5)
    assert np.array_equal(convert.wear_depth(w), r.wear_depth)
    assert w.volume == r.wear_volume and w.annual_rate == 12.5
    decoded: Any = typestore().deserialize_cdr(serialize_message(w), 'hip_mehl_msgs/msg/Wear')
    assert decoded.max_depth == w.max_depth
    st = convert.state_message(
        7, load_reference=np.ones(3), omega=np.zeros(3), dt=0.01, step_time=0.2, result=r
    )
    assert st.converged and st.regime in (State.REGIME_FULL_FILM, State.REGIME_MIXED)
    assert st.p_max == r.p_max and list(st.pressure_residuals) == list(r.pressure_residuals)
    bad = convert.state_message(
        8, load_reference=np.ones(3), omega=np.zeros(3), dt=0.01, step_time=0.0, error='why'
    )
    assert not bad.converged and bad.error == 'why' and np.isnan(bad.p_max)
    assert isinstance(deserialize_message(serialize_message(bad), State), State)
    assert isinstance(Wear(), Wear)


def test_field_shape_is_checked() -> None:
    m = PressureGrid()
    m.n_theta, m.n_phi = 3, 3
    m.pressure = convert.floats(np.zeros(4))
    with pytest.raises(HipMehlError, match='field has 4 values, grid 3 x 3 needs 9'):
        convert.pressure_fields(m)


# property-based: random field values are turned into samples or refused by name

_component = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=200, deadline=None)
@given(
    force=st.lists(_component, min_size=3, max_size=3),
    omega=st.lists(_component, min_size=3, max_size=3),
    frame=st.sampled_from(['hip', 'hip', '', 'world', 'cup', 'hip ']),
    ns=st.integers(0, 2**62),
)
def test_random_input_messages_are_read_or_refused_by_name(
    force: list[float], omega: list[float], frame: str, ns: int
) -> None:
    w, t = convert.input_messages(convert.Sample(ns, np.array(force), np.array(omega)))
    w.header.frame_id = frame
    try:
        s = convert.sample_from_messages(w, t)
    except HipMehlError as exc:
        assert f'at stamp {ns} ns' in str(exc)
        assert frame != 'hip' or not (np.all(np.isfinite(force)) and np.all(np.isfinite(omega)))
        return
    assert frame == 'hip' and s.stamp_ns == ns
    assert np.array_equal(s.force, force) and np.array_equal(s.omega, omega)


@settings(max_examples=100, deadline=None)
@given(n=st.integers(0, 40), nt=st.integers(0, 8), n_p=st.integers(0, 8))
def test_grids_of_any_size_are_read_or_refused_by_name(n: int, nt: int, n_p: int) -> None:
    m = PressureGrid()
    m.n_theta, m.n_phi = nt, n_p
    for name in ('pressure', 'contact_pressure', 'film_thickness'):
        setattr(m, name, convert.floats(np.arange(n, dtype=float)))
    try:
        fields = convert.pressure_fields(m)
    except HipMehlError as exc:
        assert f'field has {n} values, grid {nt} x {n_p} needs {nt * n_p}' in str(exc)
        return
    assert n == nt * n_p and fields['pressure'].shape == (nt, n_p)
