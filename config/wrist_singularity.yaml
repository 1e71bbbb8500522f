# Every parameter of the nodes, at its default: the paper's wrist and test path.
# Written by `python -m wrist_singularity.tools.parameter_docs` from the nodes' own
# declarations; docs/interfaces.md says the same, in tables.
# SI units (rad, rad/s, rad/s^2, s, Hz). Use:
#   ros2 run wrist_singularity controller_node --ros-args --params-file <this file>
# The keys are wildcards (/**/controller), so the file applies under any namespace
# (-r __ns:=/left); a bare "controller:" key would not.
/**/command:
  ros__parameters:
    # Tip path in the forearm frame, flat: x0, y0, z0, x1, y1, z1, ...
    waypoints: [0.0, 6.0, 0.0, 0.0, 0.0, -6.0, 6.0, 0.0, 0.0]
    # Angular speed of the hand along the path (rad/s).
    hand_rate: 0.5235987755982988
    # Highest rate of hand-rate commands (Hz); one per tip pose.
    publish_rate: 30.0
    # Angle from a waypoint, seen from the wrist centre, that counts as reached (rad).
    waypoint_tolerance: 0.001
    # Angular acceleration of the hand when starting and stopping at waypoints (rad/s^2); 0:
    # full speed at once. Keep it about 5 times below the controller's max_joint_accel.
    hand_accel: 0.0
    # Angle from an intermediate waypoint (rad) at which the tip turns for the next one, cutting
    # the corner; 0: through every waypoint. Trades path error for time at a corner on the
    # singularity.
    corner_blend: 0.0
    # Start the path once a tip pose and a controller are there.
    autostart: true
    # Angle of the tip from the path (rad) above which /diagnostics warns.
    max_path_error: 0.05
    # Message type of hand_rates, which this node sends: twist (geometry_msgs/Twist, in the hand
    # frame) or twist_stamped (geometry_msgs/TwistStamped with a frame_id and a stamp, as teleop
    # devices and MoveIt Servo send). The same on every node of a wrist. Fixed at start.
    hand_rates_type: 'twist'
    # frame_id of a TwistStamped in the hand frame {H}. Fixed at start.
    hand_frame: 'hand'
    # An arm's motion instead of the wrist's waypoints, in the base link's frame, from the tip's
    # pose at the start: line (the tip along line_offset, the orientation held) or tool_rotation
    # (the tool turns about its point); '': the waypoints. A change takes effect at the next
    # start.
    arm_motion: ''
    # Arm line: where it ends, from the tip's start (m).
    line_offset: [0.1, 0.0, 0.0]
    # Arm line: the tip speed (m/s).
    line_speed: 0.1
    # Arm tool rotation: its axis, in the base link's frame.
    rotation_axis: [0.0, 0.0, 1.0]
    # Arm tool rotation: how far the tool turns (rad).
    rotation_angle: 0.4
    # Arm tool rotation: its angular speed (rad/s).
    rotation_rate: 0.2
    # frame_id of a TwistStamped sent for an arm's motion: the base link. Fixed at start.
    arm_frame: 'base_link'
/**/controller:
  ros__parameters:
    # How hand rates become joint rates: raw (inverse Jacobian), scaled (time scaling to the
    # rate limits), redundant (fourth joint, eq. 7), gradient (fourth joint climbing the 3-axis
    # margin), pinv (pseudo-inverse of the 4-joint Jacobian), nullspace (pinv moved away from
    # the 4-axis singularity; recommended with a fourth joint) or dls (damped least squares).
    # raw is refused while output_topic is set, unless allow_raw_output.
    policy: 'scaled'
    # Actuator limit on every joint rate for the limiting policies (rad/s).
    max_joint_rate: 1.0471975511965976
    # Per joint name, first to last: its own rate limit (rad/s); a joint is held to the smaller
    # of this and max_joint_rate. Four values fit three joint names too.
    joint_rate_limits: [12.566370614359172, 12.566370614359172, 12.566370614359172, 12.566370614359172]
    # Theta of eq. 7: the fourth joint's rate under the redundant policy (rad/s).
    redundancy_rate: 0.39269908169872414
    # Limit on every joint rate change for the limiting policies (rad/s^2); 0: none. Otherwise
    # at least max_joint_rate / 1 s (on an arm, its fastest joint's rate limit), so every joint
    # can stop within a second.
    max_joint_accel: 0.0
    # dls policy: the damping lambda at the singularity (dimensionless).
    max_damping: 0.25
    # dls policy: |cos(theta)| below which the damping starts.
    damping_margin: 0.2
    # Singular values of the wrist Jacobian below this are filtered to zero at the singular set,
    # where the inverse has no value, and the wrist turns off the set for what they lose (hand
    # rad/s per joint rad/s; 0.01 is about 0.6 deg of theta).
    singular_band: 0.01
    # Stops of psi, theta, phi, alpha as lower, upper pairs (rad); the limiting policies slow
    # the wrist so that none is passed. A range of exactly 2 pi: no stops.
    joint_position_limits: [-3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793]
    # Highest rate of control steps (Hz); one step per joint state.
    control_rate: 30.0
    # Hand rates older than this (s) count as zero, so a lost commander stops the wrist. At
    # least 3 control periods.
    command_timeout: 0.5
    # With no joint state taken for this long (s) the controller commands zero. At least 3
    # control periods.
    state_timeout: 0.5
    # Hand rates whose magnitude is below this (rad/s) count as zero, under every policy.
    hand_rate_deadband: 0.001
    # Message type of hand_rates, which this node takes: twist (geometry_msgs/Twist, in the hand
    # frame) or twist_stamped (geometry_msgs/TwistStamped with a frame_id and a stamp, as teleop
    # devices and MoveIt Servo send). The same on every node of a wrist. Fixed at start.
    hand_rates_type: 'twist'
    # frame_id of a TwistStamped in the hand frame {H}. Fixed at start.
    hand_frame: 'hand'
    # frame_id of a TwistStamped given in the base frame {F}, tip_pose's frame; turned into the
    # hand frame with the measured orientation. Fixed at start.
    base_frame: 'forearm'
    # Units of hand_rates: speed_units (rad/s) or unitless (each component in [-1, 1], times
    # unitless_scale), as MoveIt Servo. Fixed at start.
    command_in_type: 'speed_units'
    # Hand rate of a unitless component of 1 (rad/s).
    unitless_scale: 0.5235987755982988
    # Start paused: zero rates until ~/pause is called with false. Fixed at start.
    start_paused: false
    # Also publish the rates as std_msgs/Float64MultiArray here (for a ros2_control velocity
    # controller), e.g. /wrist_velocity_controller/commands; empty: off. Fixed at start.
    output_topic: ''
    # The robot's names of the wrist joints in joint_states and joint_rate_cmd, first to last:
    # three (a 3-axis wrist) or four (with the redundant joint); left at the default with three
    # wrist_axes, the first three. Other joints are ignored. Fixed at start.
    joint_names: ['psi', 'theta', 'phi', 'alpha']
    # Per joint name: added to the package's angle (after the direction) to get the robot's
    # (rad). Fixed at start.
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    # Per joint name: +1 if the robot's joint turns as the package's, -1 if the other way. Fixed
    # at start.
    joint_directions: [1, 1, 1, 1]
    # Joint axes from first to last, each about the axis of that name left by the joints before
    # it: an Euler or Tait-Bryan sequence (zyx: the paper; zyz, yzy: roll-pitch-roll), and a
    # fourth letter for the redundant joint (zyxz). With three joint_names the first three.
    # Fixed at start.
    wrist_axes: 'zyxz'
    # Joint order of the Float64MultiArray output, as the velocity controller takes it: robot
    # joint names, every wrist joint among them; the others get 0. Left at its default:
    # joint_names. Fixed at start.
    output_joints: ['psi', 'theta', 'phi', 'alpha']
    # Arm: tip speed of a unitless linear component of 1 (m/s), as MoveIt Servo's scale.linear.
    unitless_linear_scale: 0.4
    # The robot URDF (its XML, as MoveIt and robot_state_publisher take it): the node drives the
    # chain from base_link to tip_link, every movable joint, under the URDF's names, rate and
    # position limits. Empty: the wrist (the other parameters). May change while running: the
    # robot stops, then follows the new one; a description that does not fit is refused with the
    # reason.
    robot_description: ''
    # Take the URDF from this std_msgs/String topic instead (reliable, transient local, as
    # robot_state_publisher publishes /robot_description); nothing moves before it arrives.
    # Empty: the robot_description parameter. Fixed at start.
    robot_description_topic: ''
    # The arm chain's first link; twists and tip_pose are in its frame. Fixed at start.
    base_link: 'base_link'
    # The arm chain's last link: the tool point the twist moves. Fixed at start.
    tip_link: 'tool0'
    # Arm, policies tolerance, pinv and nullspace: how far the tool's orientation may deviate
    # from the commanded one (rad) while the tip keeps its path; the deviation is fed back and
    # reported as orientation_deviation. 0: none, the tip slows instead (time scaling). With
    # free_axes, on the rotations the task constrains.
    orientation_tolerance: 0.0
    # Arm: rotations of the tool left free, about the tip link's axes: any of rx, ry, rz,
    # separated by spaces or commas (a torch or a drill: 'rz'); their twist components are
    # ignored, and the spare degree of freedom serves pinv and nullspace. Empty: none. Fixed at
    # start.
    free_axes: ''
    # Accept the raw policy while output_topic is set (its rates are unbounded near the
    # singularity). Fixed at start.
    allow_raw_output: false
/**/plant:
  ros__parameters:
    # Joint angles psi, theta, phi, alpha at start and on ~/reset (rad). On an arm: one per
    # chain joint, in chain order; left at the default, every joint at 0 (or at its nearer
    # limit).
    initial_positions: [1.5707963267948966, 0.0, 0.0, 0.0]
    # Stops of psi, theta, phi, alpha as lower, upper pairs (rad); a joint stops there. A range
    # of exactly 2 pi: no stops, the angle wraps.
    joint_position_limits: [-3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793, -3.141592653589793, 3.141592653589793]
    # The robot's names of the wrist joints in joint_rate_cmd and joint_states, first to last:
    # three (a 3-axis wrist) or four (with the redundant joint); left at the default with three
    # wrist_axes, the first three. Other joints are ignored. Fixed at start.
    joint_names: ['psi', 'theta', 'phi', 'alpha']
    # Per joint name: added to the package's angle (after the direction) to get the robot's
    # (rad). Fixed at start.
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    # Per joint name: +1 if the robot's joint turns as the package's, -1 if the other way. Fixed
    # at start.
    joint_directions: [1, 1, 1, 1]
    # Joint axes from first to last, each about the axis of that name left by the joints before
    # it: an Euler or Tait-Bryan sequence (zyx: the paper; zyz, yzy: roll-pitch-roll), and a
    # fourth letter for the redundant joint (zyxz). With three joint_names the first three.
    # Fixed at start.
    wrist_axes: 'zyxz'
    # The hand axis the probe or tool lies along (x in the paper; most tools z). Fixed at start.
    tool_axis: 'x'
    # Distance of the probe tip from the wrist centre.
    probe_length: 6.0
    # Frame of tip_pose: the fixed forearm frame {F}.
    frame_id: 'forearm'
    # Rate of integration steps and published states (Hz).
    integration_rate: 30.0
    # Actuator saturation: the fastest each joint turns (rad/s).
    max_joint_rate: 1.0471975511965976
    # euler, or adams_bashforth2 (the paper's eq. 8 predictor).
    integrator: 'euler'
    # A rate command older than this (s) is dropped and the joints stand still. At least 3
    # integration periods.
    command_timeout: 0.5
    # Own the time: publish /clock and step in lock with the controller (fixed at start).
    simulated_time: false
    # The robot URDF (its XML, as MoveIt and robot_state_publisher take it): the node integrates
    # the chain from base_link to tip_link, every movable joint, under the URDF's names, rate
    # and position limits. Empty: the wrist (the other parameters). May change while running:
    # the robot stops, then follows the new one; a description that does not fit is refused with
    # the reason.
    robot_description: ''
    # Take the URDF from this std_msgs/String topic instead (reliable, transient local, as
    # robot_state_publisher publishes /robot_description); nothing moves before it arrives.
    # Empty: the robot_description parameter. Fixed at start.
    robot_description_topic: ''
    # The arm chain's first link; twists and tip_pose are in its frame. Fixed at start.
    base_link: 'base_link'
    # The arm chain's last link: the tool point the twist moves. Fixed at start.
    tip_link: 'tool0'
    # With simulated_time, wall seconds a step waits for its command before going on.
    step_timeout: 0.1
/**/tip_pose:
  ros__parameters:
    # The robot URDF (its XML, as MoveIt and robot_state_publisher take it): the node follows
    # the chain from base_link to tip_link, every movable joint, under the URDF's names, rate
    # and position limits. Empty: the wrist (the other parameters). May change while running:
    # the robot stops, then follows the new one; a description that does not fit is refused with
    # the reason.
    robot_description: ''
    # Take the URDF from this std_msgs/String topic instead (reliable, transient local, as
    # robot_state_publisher publishes /robot_description); nothing moves before it arrives.
    # Empty: the robot_description parameter. Fixed at start.
    robot_description_topic: ''
    # The arm chain's first link; twists and tip_pose are in its frame. Fixed at start.
    base_link: 'base_link'
    # The arm chain's last link: the tool point the twist moves. Fixed at start.
    tip_link: 'tool0'
    # The robot's names of the wrist joints in joint_states, first to last: three (a 3-axis
    # wrist) or four (with the redundant joint); left at the default with three wrist_axes, the
    # first three. Other joints are ignored. Fixed at start.
    joint_names: ['psi', 'theta', 'phi', 'alpha']
    # Per joint name: added to the package's angle (after the direction) to get the robot's
    # (rad). Fixed at start.
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    # Per joint name: +1 if the robot's joint turns as the package's, -1 if the other way. Fixed
    # at start.
    joint_directions: [1, 1, 1, 1]
    # Joint axes from first to last, each about the axis of that name left by the joints before
    # it: an Euler or Tait-Bryan sequence (zyx: the paper; zyz, yzy: roll-pitch-roll), and a
    # fourth letter for the redundant joint (zyxz). With three joint_names the first three.
    # Fixed at start.
    wrist_axes: 'zyxz'
    # The hand axis the probe or tool lies along (x in the paper; most tools z). Fixed at start.
    tool_axis: 'x'
    # Distance of the probe tip from the wrist centre.
    probe_length: 6.0
    # Frame of tip_pose: the fixed forearm frame {F}.
    frame_id: 'forearm'
/**/markers:
  ros__parameters:
    # The robot URDF (its XML, as MoveIt and robot_state_publisher take it): the node draws the
    # chain from base_link to tip_link, every movable joint, under the URDF's names, rate and
    # position limits. Empty: the wrist (the other parameters). May change while running: the
    # robot stops, then follows the new one; a description that does not fit is refused with the
    # reason.
    robot_description: ''
    # Take the URDF from this std_msgs/String topic instead (reliable, transient local, as
    # robot_state_publisher publishes /robot_description); nothing moves before it arrives.
    # Empty: the robot_description parameter. Fixed at start.
    robot_description_topic: ''
    # The arm chain's first link; twists and tip_pose are in its frame. Fixed at start.
    base_link: 'base_link'
    # The arm chain's last link: the tool point the twist moves. Fixed at start.
    tip_link: 'tool0'
    # The robot's names of the wrist joints in joint_states, first to last: three (a 3-axis
    # wrist) or four (with the redundant joint); left at the default with three wrist_axes, the
    # first three. Other joints are ignored. Fixed at start.
    joint_names: ['psi', 'theta', 'phi', 'alpha']
    # Per joint name: added to the package's angle (after the direction) to get the robot's
    # (rad). Fixed at start.
    joint_offsets: [0.0, 0.0, 0.0, 0.0]
    # Per joint name: +1 if the robot's joint turns as the package's, -1 if the other way. Fixed
    # at start.
    joint_directions: [1, 1, 1, 1]
    # Joint axes from first to last, each about the axis of that name left by the joints before
    # it: an Euler or Tait-Bryan sequence (zyx: the paper; zyz, yzy: roll-pitch-roll), and a
    # fourth letter for the redundant joint (zyxz). With three joint_names the first three.
    # Fixed at start.
    wrist_axes: 'zyxz'
    # The hand axis the probe or tool lies along (x in the paper; most tools z). Fixed at start.
    tool_axis: 'x'
    # Distance of the probe tip from the wrist centre.
    probe_length: 6.0
    # Frame of tip_pose: the fixed forearm frame {F}.
    frame_id: 'forearm'
    # Highest rate of published markers (Hz), by the states' stamps.
    marker_rate: 10.0
    # Tips kept in the trail, one per published marker array, newest last (at most 100000).
    trail_length: 300
