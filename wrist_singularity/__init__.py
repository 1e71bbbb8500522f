"""
Controlled passage of a Z-Y-X robot wrist through its singularity.

The ROS-free core: :mod:`~wrist_singularity.kinematics`,
:mod:`~wrist_singularity.euler_parameters`, :mod:`~wrist_singularity.policies`,
:mod:`~wrist_singularity.path`, :mod:`~wrist_singularity.wrist_model`,
:mod:`~wrist_singularity.simulation` and :mod:`~wrist_singularity.analysis`.
The nodes (``*_node`` modules) convert messages and call the core.
"""
