<?xml version="1.0"?>
<robot name="wrist_singularity">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <link name="forearm">
    <visual><geometry><sphere radius="0.3"/></geometry><material name="grey"/></visual>
  </link>
  <link name="psi_link">
  </link>
  <link name="theta_link">
  </link>
  <link name="phi_link">
  </link>
  <link name="hand">
    <visual><origin xyz="3 0 0" rpy="0 1.57079632679 0"/><geometry><cylinder radius="0.15" length="6"/></geometry><material name="grey"/></visual>
  </link>
  <link name="probe_tip"/>
  <joint name="psi" type="continuous">
    <parent link="forearm"/>
    <child link="psi_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="theta" type="continuous">
    <parent link="psi_link"/>
    <child link="theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="phi" type="continuous">
    <parent link="theta_link"/>
    <child link="phi_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="alpha" type="continuous">
    <parent link="phi_link"/>
    <child link="hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="probe_tip_joint" type="fixed">
    <parent link="hand"/>
    <child link="probe_tip"/>
    <origin xyz="6 0 0" rpy="0 0 0"/>
  </joint>
</robot>
