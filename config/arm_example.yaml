# An example for a real arm: six joints, of which the last three are the wrist, and a
# ros2_control forward_velocity_controller that takes a six-element Float64MultiArray.
# Copy it, and put your robot's names, zeros and senses in. Use it after the shipped
# file, so that it overrides only what it names:
#   ros2 launch wrist_singularity wrist_singularity.launch.py use_plant:=false \
#     params_file:=my_arm.yaml
# wrist_axes describes the wrist's geometry (yzy: a UR-type roll-pitch-roll wrist), the
# joint names, offsets and senses map the robot's joints onto it. docs/robot.md goes
# through it.
/**/controller:
  ros__parameters:
    policy: scaled                       # 3 wrist joints: raw, scaled or dls
    joint_names: [wrist_1_joint, wrist_2_joint, wrist_3_joint]
    joint_offsets: [0.3, -1.5707963267948966, 0.0]   # rad, robot = direction * package + offset
    joint_directions: [1, -1, 1]
    wrist_axes: yzy
    joint_rate_limits: [1.0471975511965976, 0.7853981633974483, 1.0471975511965976]  # 60, 45, 60 deg/s
    output_topic: /forward_velocity_controller/commands
    output_joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
    hand_rates_type: twist_stamped       # from a teleop device or MoveIt Servo
    base_frame: forearm                  # TwistStamped frame_id of base-frame commands
    start_paused: true                   # nothing moves until: ros2 service call /controller/pause std_srvs/srv/SetBool "{data: false}"
/**/tip_pose:
  ros__parameters:
    joint_names: [wrist_1_joint, wrist_2_joint, wrist_3_joint]
    joint_offsets: [0.3, -1.5707963267948966, 0.0]
    joint_directions: [1, -1, 1]
    wrist_axes: yzy
    tool_axis: 'y'                       # quoted: a bare y is a YAML boolean
    probe_length: 0.2                    # m, the tool's length
/**/markers:
  ros__parameters:
    joint_names: [wrist_1_joint, wrist_2_joint, wrist_3_joint]
    joint_offsets: [0.3, -1.5707963267948966, 0.0]
    joint_directions: [1, -1, 1]
    wrist_axes: yzy
    tool_axis: 'y'
    probe_length: 0.2
/**/command:
  ros__parameters:
    autostart: false                     # the path starts only on: ros2 service call /command/start std_srvs/srv/Trigger
    hand_rates_type: twist_stamped       # as the controller takes them
