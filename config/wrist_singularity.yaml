# Every parameter of the nodes, at its default: the paper's wrist and test path.
# SI units (rad, rad/s, rad/s^2, s, Hz). docs/interfaces.md says what each one does.
# Use: ros2 run wrist_singularity controller_node --ros-args --params-file <this file>
# The keys are wildcards (/**/controller), so the file applies under any namespace
# (-r __ns:=/left); a bare "controller:" key would not.
/**/command:
  ros__parameters:
    waypoints: [0.0, 6.0, 0.0, 0.0, 0.0, -6.0, 6.0, 0.0, 0.0]   # tip path in the forearm frame
    hand_rate: 0.5235987755982988        # 30 deg/s
    publish_rate: 30.0
    waypoint_tolerance: 0.001            # rad
    hand_accel: 0.0                      # rad/s^2; 0: full speed at once
    corner_blend: 0.0                    # rad; > 0 cuts corners instead of stopping in them
    autostart: true
    max_path_error: 0.05                 # rad; /diagnostics warns above it
    hand_rates_type: twist               # twist | twist_stamped: as the controller takes them
    hand_frame: hand                     # frame_id of a TwistStamped
/**/controller:
  ros__parameters:
    policy: scaled                       # raw | scaled | redundant | gradient | dls
    max_joint_rate: 1.0471975511965976   # 60 deg/s
    # per joint name, its own rate limit (rad/s); each joint gets the smaller of it and max_joint_rate
    joint_rate_limits: [12.566370614359172, 12.566370614359172, 12.566370614359172, 12.566370614359172]
    redundancy_rate: 0.39269908169872414 # pi/8 rad/s = 22.5 deg/s, Theta of eq. 7
    max_joint_accel: 0.0                 # rad/s^2; 0: none
    max_damping: 0.25                    # dls: lambda at the singularity
    damping_margin: 0.2                  # dls: |cos(theta)| where the damping starts
    # lower, upper stop of psi, theta, phi, alpha (rad); a range of 2 pi: no stops
    joint_position_limits: [-3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793]
    control_rate: 30.0
    command_timeout: 0.5
    state_timeout: 0.5                   # s; zero rates when no joint state is taken for this long
    joint_names: [psi, theta, phi, alpha]   # the robot's wrist joints, first to last: 3 or 4
    joint_offsets: [0.0, 0.0, 0.0, 0.0]     # rad, added to the package's angle
    joint_directions: [1, 1, 1, 1]          # +1, or -1 for a joint turning the other way
    wrist_axes: zyxz                     # joint axes first to last; zyz, yzy: roll-pitch-roll
    hand_rate_deadband: 0.001            # rad/s; smaller hand rates count as zero
    hand_rates_type: twist               # twist | twist_stamped (frame_id hand_frame or base_frame)
    hand_frame: hand
    base_frame: forearm                  # the frame of tip_pose
    command_in_type: speed_units         # speed_units (rad/s) | unitless (within [-1, 1])
    unitless_scale: 0.5235987755982988   # rad/s of a unitless 1: 30 deg/s
    start_paused: false                  # true: zero rates until ~/pause false
    output_topic: ''                     # e.g. /wrist_velocity_controller/commands; '' is off
    output_joints: [psi, theta, phi, alpha]
    allow_raw_output: false              # raw is refused while output_topic is set, unless true
/**/tip_pose:
  ros__parameters:
    joint_names: [psi, theta, phi, alpha]
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    joint_directions: [1, 1, 1, 1]
    wrist_axes: zyxz                     # joint axes first to last; zyz, yzy: roll-pitch-roll
    tool_axis: x                         # the hand axis the tool lies along
    probe_length: 6.0
    frame_id: forearm
/**/markers:
  ros__parameters:
    joint_names: [psi, theta, phi, alpha]
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    joint_directions: [1, 1, 1, 1]
    wrist_axes: zyxz                     # joint axes first to last; zyz, yzy: roll-pitch-roll
    tool_axis: x                         # the hand axis the tool lies along
    probe_length: 6.0
    frame_id: forearm
    marker_rate: 10.0                    # Hz
    trail_length: 300                    # tips, one per marker array: 30 s at 10 Hz
/**/plant:
  ros__parameters:
    initial_positions: [1.5707963267948966, 0.0, 0.0, 0.0]  # psi = 90 deg
    # lower, upper stop of psi, theta, phi, alpha (rad); a range of 2 pi: no stops
    joint_position_limits: [-3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793]
    probe_length: 6.0
    integration_rate: 30.0
    max_joint_rate: 1.0471975511965976   # actuator saturation, 60 deg/s
    integrator: euler                    # euler | adams_bashforth2
    frame_id: forearm
    command_timeout: 0.5
    joint_names: [psi, theta, phi, alpha]
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    joint_directions: [1, 1, 1, 1]
    wrist_axes: zyxz                     # joint axes first to last; zyz, yzy: roll-pitch-roll
    tool_axis: x                         # the hand axis the tool lies along
    simulated_time: false                # own /clock and step in lock with the controller
    step_timeout: 0.1
