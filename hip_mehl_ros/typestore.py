"""The rosbags type store: ROS 2 Jazzy's types plus hip_mehl_msgs, registered from the very
``.msg`` files that rosidl compiles for rclpy (one definition of each message)."""

from __future__ import annotations

import sys
from functools import cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from hip_mehl_ros.errors import HipMehlError

PACKAGE = 'hip_mehl_msgs'
MESSAGES = ('PressureGrid', 'Wear', 'State')


def msg_dir() -> Path:
    """Directory of the ``.msg`` files: the source tree, else the installed share dir."""
    candidates = [
        Path(__file__).resolve().parents[1] / 'msg_defs' / PACKAGE / 'msg',
        Path(sys.prefix) / 'share' / PACKAGE / 'msg',
    ]
    for path in candidates:
        if all((path / f'{m}.msg').is_file() for m in MESSAGES):
            return path
    msg = f'cannot find the {PACKAGE} .msg files (looked in {", ".join(map(str, candidates))})'
    raise HipMehlError(msg)


@cache
def typestore() -> Typestore:
    """Jazzy's type store with hip_mehl_msgs registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for name in MESSAGES:
        text = (msg_dir() / f'{name}.msg').read_text()
        types.update(get_types_from_msg(text, f'{PACKAGE}/msg/{name}'))
    store.register(types)
    return store
