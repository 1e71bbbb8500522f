# Parameters of the three nodes on the paper's test path, SI units (rad, rad/s, Hz).
# Use: ros2 run wrist_singularity controller_node --ros-args --params-file <this file>
command:
  ros__parameters:
    waypoints: [0.0, 6.0, 0.0, 0.0, 0.0, -6.0, 6.0, 0.0, 0.0]
    hand_rate: 0.5235987755982988        # 30 deg/s
    publish_rate: 30.0
    waypoint_tolerance: 0.001
    corner_blend: 0.0                    # rad; > 0 cuts corners instead of stopping in them
    max_path_error: 0.05                 # rad; /diagnostics warns above it
    autostart: true
controller:
  ros__parameters:
    policy: scaled                       # raw | scaled | redundant | gradient | dls
    max_joint_rate: 1.0471975511965976   # 60 deg/s
    redundancy_rate: 0.39269908169872414 # pi/8 rad/s = 22.5 deg/s, Theta of eq. 7
    max_damping: 0.25                    # dls: lambda at the singularity
    damping_margin: 0.2                  # dls: |cos(theta)| where the damping starts
    control_rate: 30.0
    command_timeout: 0.5
    # lower, upper stop of psi, theta, phi, alpha (rad); a range of 2 pi: no stops
    joint_position_limits: [-3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793]
plant:
  ros__parameters:
    initial_positions: [1.5707963267948966, 0.0, 0.0, 0.0]  # psi = 90 deg
    probe_length: 6.0
    integration_rate: 30.0
    max_joint_rate: 1.0471975511965976   # actuator saturation, 60 deg/s
    integrator: euler
    frame_id: forearm
    command_timeout: 0.5
    joint_position_limits: [-3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793]
