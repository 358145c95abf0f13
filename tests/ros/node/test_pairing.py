"""Wrench and twist paired by stamp, and the ones that will find no partner."""

from __future__ import annotations

import pytest

from hip_mehl_ros.node.pairing import Pair, StampPairing, Unpaired


def test_equal_stamps_pair_in_either_order() -> None:
    p = StampPairing()
    assert p.add('wrench', 10, 'w10', 0.0) == []
    assert p.add('twist', 10, 't10', 0.0) == [Pair('w10', 't10')]
    assert p.add('twist', 20, 't20', 0.0) == []
    assert p.add('wrench', 20, 'w20', 0.0) == [Pair('w20', 't20')]
    assert not p.wrenches and not p.twists


def test_without_a_tolerance_near_stamps_do_not_pair() -> None:
    p = StampPairing()
    p.add('wrench', 1_000, 'w', 0.0)
    assert p.add('twist', 1_001, 't', 0.0) == []


def test_within_the_tolerance_the_nearest_twist_pairs() -> None:
    p = StampPairing()
    p.add('twist', 1_000_000, 'far', 0.0)
    p.add('twist', 10_400_000, 'near', 0.0)
    events = p.add('wrench', 10_000_000, 'w', 0.001)  # 1 ms
    # the twist 9 ms before the pair will find no wrench now: answered first, then the pair
    assert isinstance(events[0], Unpaired) and events[0].ns == 1_000_000
    assert 'unpaired twist: no wrench within sync_tolerance = 0.001 s' in events[0].reason
    assert 'before the pair at 10000000 ns' in events[0].reason
    assert events[1:] == [Pair('w', 'near')]


def test_a_pair_leaves_the_older_partnerless_messages_unpaired_in_stamp_order() -> None:
    p = StampPairing()
    p.add('wrench', 30, 'w30', 0.0)
    p.add('wrench', 10, 'w10', 0.0)
    p.add('twist', 20, 't20', 0.0)
    events = p.add('twist', 30, 't30', 0.0)
    unpaired = [e for e in events if isinstance(e, Unpaired)]
    assert [e.ns for e in unpaired] == [10, 20]
    assert events[-1] == Pair('w30', 't30')
    assert 'unpaired wrench' in unpaired[0].reason and 'unpaired twist' in unpaired[1].reason


def test_an_unknown_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="kind 'force'"):
        StampPairing().add('force', 1, None, 0.0)
