<?xml version="1.0"?>
<!--
  A KUKA KR 6 R900 sixx-class arm with a spherical wrist, kinematics only.
  Source, the joint origins of ros-industrial's kuka_kr6_support (kr6r900sixx), A1 0.400 m up,
  A2 0.025 m out, A3 0.455 m, A4 0.035 m up, A5 0.420 m out, the flange 0.080 m beyond A5
  (tool0 with z along the flange's axis); the axis senses, ranges and rates of that package
  (A1 +-170 deg, A2 -190..45, A3 -120..156, A4 +-185, A5 +-120, A6 +-350;
  360, 300, 360, 381, 388, 615 deg/s), which follow KUKA's data sheet.
  At the all-zero pose A4 and A6 are aligned (A5 = 0), a wrist singularity.
  Checked against these figures in test/core/test_arm.py.
-->
<robot name="kr6_class">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="tool0"/>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.400" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="6.283185307179586" effort="0"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.3161255787892263" upper="0.7853981633974483" velocity="5.235987755982989" effort="0"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.455 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.722713633111154" velocity="6.283185307179586" effort="0"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" velocity="6.649704450098396" effort="0"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.420 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.771877497737998" effort="0"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" velocity="10.733774899765127" effort="0"/>
  </joint>
  <joint name="joint_a6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.080 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
