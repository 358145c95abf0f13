"""The live node and what runs with it.

:mod:`~hip_mehl_ros.node.mehl_node` (the node, which wires the rest),
:mod:`~hip_mehl_ros.node.parameters` (what it declares and checks),
:mod:`~hip_mehl_ros.node.pairing` (wrench and twist by stamp),
:mod:`~hip_mehl_ros.node.inbox` (the queue to the worker),
:mod:`~hip_mehl_ros.node.inputs` (a sample in the cup frame, its time step),
:mod:`~hip_mehl_ros.node.answers` (publishing one answer), :mod:`~hip_mehl_ros.node.pace`
(the real-time factor), :mod:`~hip_mehl_ros.node.projection` (the annual wear rates),
:mod:`~hip_mehl_ros.node.checkpoint` (its state on disk),
:mod:`~hip_mehl_ros.node.solver_process` (the solver in a process of its own) and
:mod:`~hip_mehl_ros.node.live_view` (Foxglove).
"""
