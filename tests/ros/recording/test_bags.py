"""Input bags: make-bag round trips through rosbags and mcap-ros2-support; the committed
default bags regenerate to the same messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hip_mehl_ros.cli import main
from hip_mehl_ros.convert import Sample
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.recording import bags
from solver.gait import make_cycle

ROOT = Path(__file__).resolve().parents[3]


def _mcap_messages(path: Path) -> dict[str, list]:
    from mcap_ros2.reader import read_ros2_messages

    out: dict[str, list] = {}
    for m in read_ros2_messages(str(next(path.glob('*.mcap')))):
        out.setdefault(m.channel.topic, []).append(m)
    return out


def test_make_bag_round_trip(tmp_path: Path) -> None:
    out = tmp_path / 'iso'
    assert (
        main(
            ['make-bag', '--source', 'iso14242', '--rate', '40', '--cycles', '2', '--out', str(out)]
        )
        == 0
    )
    cycle = make_cycle('iso14242', samples_per_cycle=40, cycles=2)
    samples = bags.read_samples(out)
    assert len(samples) == 80
    assert np.allclose([s.force for s in samples], cycle.load)
    assert np.allclose([s.omega for s in samples], cycle.omega)
    assert [s.stamp_ns for s in samples] == [round(t * 1e9) for t in cycle.time]
    data = bags.info(out)
    assert data['topics'] == {
        '/hip/wrench': {'type': 'geometry_msgs/msg/WrenchStamped', 'count': 80},
        '/hip/twist': {'type': 'geometry_msgs/msg/TwistStamped', 'count': 80},
    }
    assert data['custom_data']['hip_mehl.source'] == 'iso14242'
    assert 'reconstruction' in data['custom_data']['hip_mehl.description']
    mc = _mcap_messages(out)
    assert len(mc['/hip/wrench']) == 80
    first = mc['/hip/wrench'][0]
    assert first.schema.encoding == 'ros2msg' and first.ros_msg.header.frame_id == 'hip'
    assert first.ros_msg.wrench.force.y == pytest.approx(cycle.load[0, 1])
    assert mc['/hip/twist'][5].ros_msg.twist.angular.z == pytest.approx(cycle.omega[5, 2])
    assert (out / 'ATTRIBUTION.md').is_file()


BAG_RTOL = 1e-12
"""Regenerated bags against the committed ones: the resampling (splines, filters) of the
gait data runs in floating point, and another CPU or BLAS may round its last bits
otherwise (6.5e-16 relative was seen on an AMD EPYC); 1e-12 is far below any change of the
data or of how it is made. The stamps are integers and must be equal."""


def same_samples(a: list[Sample], b: list[Sample], rtol: float = BAG_RTOL) -> bool:
    """Whether two bags' samples are the same: equal stamps, forces and angular velocities
    within ``rtol`` of the largest magnitude of each."""
    if [s.stamp_ns for s in a] != [s.stamp_ns for s in b]:
        return False
    for name in ('force', 'omega'):
        x = np.array([getattr(s, name) for s in a])
        y = np.array([getattr(s, name) for s in b])
        if x.shape != y.shape or np.max(np.abs(x - y)) > rtol * np.max(np.abs(y)):
            return False
    return True


def test_the_bag_comparison_takes_the_last_bit_and_not_a_change() -> None:
    samples = bags.read_samples(ROOT / 'bags' / 'subject01-1cycle')

    def nudged(factor: float | None) -> list[Sample]:
        out = []
        for s in samples:
            f = np.asarray(s.force, dtype=float)
            f = np.nextafter(f, np.inf) if factor is None else f * (1 + factor)
            out.append(s._replace(force=f))
        return out

    assert same_samples(nudged(None), samples)
    assert not same_samples(nudged(1e-6), samples)


@pytest.mark.parametrize(
    ('name', 'args'),
    [
        ('subject01-1cycle', ['--source', 'opensim-subject01']),
        ('subject01-10cycles', ['--source', 'opensim-subject01', '--cycles', '10']),
        ('iso14242-1cycle', ['--source', 'iso14242']),
        ('normal-iso14242-1cycle', ['--source', 'opensim-normal', '--load', 'iso14242']),
    ],
)
def test_default_bags_regenerate(tmp_path: Path, name: str, args: list[str]) -> None:
    out = tmp_path / name
    assert main(['make-bag', *args, '--out', str(out)]) == 0
    committed = ROOT / 'bags' / name
    assert same_samples(bags.read_samples(out), bags.read_samples(committed))
    assert bags.custom_data(out) == bags.custom_data(committed)
    assert 'CC BY 3.0' in (committed / 'ATTRIBUTION.md').read_text() or name.startswith('iso')


def test_unpaired_or_foreign_bags_are_refused(tmp_path: Path) -> None:
    with pytest.raises(HipMehlError, match='not a rosbag2 directory'):
        bags.read_samples(tmp_path)
    with pytest.raises(HipMehlError, match="no topic '/nope'"):
        list(bags.echo(ROOT / 'bags' / 'iso14242-1cycle', '/nope'))


def test_bag_info_and_echo_commands(capsys: pytest.CaptureFixture[str]) -> None:
    bag = ROOT / 'bags' / 'subject01-1cycle'
    assert main(['bag', 'info', str(bag)]) == 0
    text = capsys.readouterr().out
    assert '/hip/wrench  geometry_msgs/msg/WrenchStamped' in text and '70 msgs' in text
    assert main(['bag', 'echo', str(bag), '/hip/twist', '-n', '2']) == 0
    text = capsys.readouterr().out
    assert text.count('---') == 2 and '"angular"' in text
    assert main(['bag', 'info', str(bag.parent / 'missing')]) == 2
    assert 'not a rosbag2 directory' in capsys.readouterr().err


def test_repair_recovers_a_killed_recording(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    from hip_mehl_msgs.msg import PressureGrid
    from rclpy.serialization import serialize_message

    from hip_mehl_ros.convert import floats, pressure_fields
    from hip_mehl_ros.typestore import typestore

    writer = bags.open_writer(tmp_path / 'rec')
    conn = writer.add_connection(
        '/mehl/pressure', 'hip_mehl_msgs/msg/PressureGrid', typestore=typestore()
    )
    for k in range(200):
        m = PressureGrid()
        m.header.stamp.sec = k
        m.n_theta = m.n_phi = 41
        # the node always fills the node angles (rosbags 0.11.9 pads an empty float64[]
        # where Fast-CDR does not, so an empty one here would not read back)
        m.theta = m.phi = floats(np.linspace(0.0, np.pi, 41))
        m.pressure = floats(np.full(41 * 41, float(k)))
        m.contact_pressure = m.film_thickness = floats(np.zeros(41 * 41))
        writer.write(conn, k * 1_000_000_000, serialize_message(m))
    # the recording process dies here: what is on disk is all there is
    shutil.copytree(tmp_path / 'rec', tmp_path / 'killed')
    writer.close()
    killed = tmp_path / 'killed'
    (killed / 'initial_state.npz').write_bytes(b'the checkpoint a resumed node started from')
    assert not (killed / 'metadata.yaml').exists()
    with pytest.raises(HipMehlError, match='not a rosbag2 directory'):
        bags.info(killed)
    assert main(['bag', 'repair', str(killed)]) == 0
    assert 'recovered' in capsys.readouterr().out
    repaired = tmp_path / 'killed-repaired'
    data = bags.info(repaired)
    count = data['topics']['/mehl/pressure']['count']
    assert 100 <= count < 200  # every complete 1 MiB chunk; the one being written is lost
    from rosbags.highlevel import AnyReader

    with AnyReader([repaired], default_typestore=typestore()) as reader:
        values = [
            pressure_fields(reader.deserialize(raw, c.msgtype))['pressure'][0, 0]
            for c, _, raw in reader.messages()
        ]
    assert values == [float(k) for k in range(count)]
    assert (repaired / 'initial_state.npz').read_bytes() == (
        killed / 'initial_state.npz'
    ).read_bytes()


def _bag(path: Path, topics: dict[str, str], samples: int = 0) -> Path:
    """A bag with these topics (name: type) and ``samples`` subject01 samples on the input
    topics it has."""
    from hip_mehl_ros.convert import Sample, bag_input_messages
    from hip_mehl_ros.typestore import typestore

    store = typestore()
    writer = bags.open_writer(path)
    conns = {t: writer.add_connection(t, kind, typestore=store) for t, kind in topics.items()}
    for k in range(samples):
        w, tw = bag_input_messages(
            Sample(k * 10**7, np.array([0.0, 900.0, 0.0]), np.ones(3)), store
        )
        for topic, m, kind in (
            (bags.WRENCH_TOPIC, w, bags.WRENCH_TYPE),
            (bags.TWIST_TOPIC, tw, bags.TWIST_TYPE),
        ):
            if topic in conns:
                writer.write(conns[topic], k * 10**7, store.serialize_cdr(m, kind))
    writer.close()
    return path


@pytest.mark.parametrize(
    ('case', 'expected'),
    [
        ('missing', 'needs topics /hip/wrench and /hip/twist, has no /hip/twist'),
        ('wrong type', 'topic /hip/twist has type geometry_msgs/msg/Vector3Stamped, expected'),
        ('empty', 'no samples'),
        ('truncated', 'cannot be read'),
    ],
)
def test_broken_input_bags_are_named_and_exit_non_zero(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, expected: str
) -> None:
    both = {bags.WRENCH_TOPIC: bags.WRENCH_TYPE, bags.TWIST_TOPIC: bags.TWIST_TYPE}
    if case == 'missing':
        bag = _bag(tmp_path / 'bag', {bags.WRENCH_TOPIC: bags.WRENCH_TYPE}, 3)
    elif case == 'wrong type':
        kinds = {**both, bags.TWIST_TOPIC: 'geometry_msgs/msg/Vector3Stamped'}
        bag = _bag(tmp_path / 'bag', kinds)
    elif case == 'empty':
        bag = _bag(tmp_path / 'bag', both)
    else:
        bag = _bag(tmp_path / 'bag', both, 400)
        mcap = next(bag.glob('*.mcap'))
        mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    assert main(['replay', str(bag), '--out', str(tmp_path / 'out'), '--quiet']) == 2
    err = capsys.readouterr().err
    assert expected in err and 'Traceback' not in err
    assert not (tmp_path / 'out').exists()  # nothing half-written


def test_a_killed_recording_loses_at_most_the_last_second(tmp_path: Path) -> None:
    import shutil

    from hip_mehl_msgs.msg import PressureGrid
    from rclpy.serialization import serialize_message

    from hip_mehl_ros.convert import floats
    from hip_mehl_ros.recording.recorder import CHUNK_SECONDS, close_chunk_if_due
    from hip_mehl_ros.typestore import typestore

    writer = bags.open_writer(tmp_path / 'rec')
    conn = writer.add_connection(
        '/mehl/pressure', 'hip_mehl_msgs/msg/PressureGrid', typestore=typestore()
    )
    closed, rate = 0.0, 10  # a coarse grid: 10 small messages a second, far below 1 MiB
    for k in range(45):
        now = k / rate
        m = PressureGrid()
        m.header.stamp.sec = k
        m.n_theta = m.n_phi = 5
        m.theta = m.phi = floats(np.linspace(0.0, np.pi, 5))
        m.pressure = m.contact_pressure = m.film_thickness = floats(np.zeros(25))
        writer.write(conn, k * 1_000_000_000, serialize_message(m))
        closed = close_chunk_if_due(writer, closed, now)
    shutil.copytree(tmp_path / 'rec', tmp_path / 'killed')  # killed hard at t = 4.4 s
    writer.close()
    assert main(['bag', 'repair', str(tmp_path / 'killed')]) == 0
    count = bags.info(tmp_path / 'killed-repaired')['topics']['/mehl/pressure']['count']
    assert 45 - count <= CHUNK_SECONDS * rate + 1  # at most the last second is lost
