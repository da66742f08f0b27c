<?xml version="1.0"?>
<!-- o7: a 7-DOF arm written for the tests (issue 33), with offsets at the shoulder (0.07 m),
     the elbow (0.07 m) and the wrist (0.01 m) like the arms of the Baxter kind: no closed form
     of the paper's kind, so the planner uses its numerical IK. Our own numbers. -->
<robot name="o7">
  <link name="o7_base">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="o7_l1">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_l2">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_l3">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_l4">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_l5">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_l6">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_l7">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="o7_tool">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="o7_s0" type="revolute">
    <parent link="o7_base"/><child link="o7_l1"/>
    <origin xyz="0 0 0.27" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="1.7" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_s1" type="revolute">
    <parent link="o7_l1"/><child link="o7_l2"/>
    <origin xyz="0.07 0 0" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.1" upper="1.0" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_e0" type="revolute">
    <parent link="o7_l2"/><child link="o7_l3"/>
    <origin xyz="0 0 0" rpy="1.5708 0 1.5708"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_e1" type="revolute">
    <parent link="o7_l3"/><child link="o7_l4"/>
    <origin xyz="0.07 0 0.36" rpy="-1.5708 -1.5708 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.6" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_w0" type="revolute">
    <parent link="o7_l4"/><child link="o7_l5"/>
    <origin xyz="0.37 0 0" rpy="1.5708 0 1.5708"/><axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_w1" type="revolute">
    <parent link="o7_l5"/><child link="o7_l6"/>
    <origin xyz="0.01 0 0" rpy="-1.5708 -1.5708 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.55" upper="2.1" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_w2" type="revolute">
    <parent link="o7_l6"/><child link="o7_l7"/>
    <origin xyz="0.23 0 0" rpy="1.5708 0 1.5708"/><axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" effort="80" velocity="2.0"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="o7_tool_joint" type="fixed"><parent link="o7_l7"/><child link="o7_tool"/><origin xyz="0 0 0.12" rpy="0 0 0"/></joint>
</robot>
