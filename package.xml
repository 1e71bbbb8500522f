<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wrist_singularity</name>
  <version>0.1.0</version>
  <description>
    Controlled passage of any spherical robot wrist, with three or four joints, through its
    singularity, after Jeon, Park, Oh and Yeom: seven policies (raw inverse Jacobian, time
    scaling, the paper's redundant fourth joint, a gradient policy on the singularity
    margin, the 4-joint pseudo-inverse, its null-space variant and damped least squares),
    as command, controller and kinematic plant nodes.
  </description>
  <maintainer email="wrist-singularity@example.com">wrist_singularity maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- the whole arm only: kinematics from its URDF (PyPI pin) -->
  <exec_depend>pinocchio</exec_depend>
  <!-- the arm's singular value decompositions: Eigen's, through pinocchio's own bindings -->
  <exec_depend>eigenpy</exec_depend>
  <!-- the arm's tolerance policy only: its QP solver (PyPI proxsuite) -->
  <exec_depend>proxsuite</exec_depend>
  <!-- comparison run and report only; rosbags (bag writing) comes from pip: pip install rosbags -->
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <!-- benchmarks/jog_floor.py and its test: HiGHS's linear programmes -->
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
