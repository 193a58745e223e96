<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>nd_ik</name>
  <version>0.1.0</version>
  <description>Joint-trajectory node: Pinocchio kinematics, M-ZNN singularity-robust CLIK, superquadric APF planner, baselines.</description>
  <maintainer email="team@neuro-dynamic.dev">neuro-dynamic team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>nd_common</exec_depend>
  <exec_depend>nd_model</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
