"""Exceptions of the ROS side of hip-mehl."""

from __future__ import annotations


class HipMehlError(Exception):
    """A bag, stream, parameter or command line problem (the message says what and where)."""
