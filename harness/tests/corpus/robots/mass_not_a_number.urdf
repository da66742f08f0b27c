<?xml version="1.0"?>
<!--
  cp7: the 7-DOF redundant arm of the configuration-plane paper, written for this project.

  The paper's Table 1 (joint parameters) is lost; these are our dimensions (DESIGN.md 3.2).
  At q = 0 the arm stands straight up along +z of cp7_base. All lengths in m, angles in rad.

    cp7_joint1  roll   z = 0.10   base column to J2: 0.20 (J2 at 0.30 above the base)
    cp7_joint2  swing  z = 0.30   upper arm J2-J3: 0.40
    cp7_joint3  swing  z = 0.70   forearm J3-J4: 0.30, with a fixed 90 deg twist about the
                                  forearm axis halfway (cp7_forearm_twist, z = 0.85), the
                                  paper's "connecting angle rotated 90 deg"
    cp7_joint4  swing  z = 1.00   axis perpendicular to J2/J3 (the redundancy parameter psi)
    cp7_joint5  roll   z = 1.10   J4 link to the wrist centre: 0.20
    cp7_joint6  swing  z = 1.20   wrist centre: J5, J6 and J7 axes meet here
    cp7_joint7  roll   z = 1.25
    cp7_tool           z = 1.30   tool frame 0.10 beyond the wrist centre (planner tip link)

  Configuration planes (derived automatically by the planner): P1 = {J1, J2, J3},
  P2 = {fixed 90 deg twist, J4}, P3 = {J5, J6}, P4 = {J7}.

  Limits: +-170 deg on roll joints, +-120 deg on swing joints; velocity 1.5-2.5 rad/s;
  efforts of a real arm of this size (the worst static gravity torque on J2 with the arm
  horizontal is about 73 N m against 150 N m available).
  Inertials: thin-walled aluminium tubes (radius 0.05 m), I_axial = m r^2,
  I_transverse = m (r^2 / 2 + L^2 / 12), centre of mass at mid-link.
-->
<robot name="cp7">
  <link name="cp7_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.03227" ixy="0" ixz="0" iyy="0.03227" iyz="0" izz="0.0512"/>
    </inertial>
  </link>
  <link name="cp7_link1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="four"/>
      <inertia ixx="0.01833" ixy="0" ixz="0" iyy="0.01833" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="cp7_link2">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.07292" ixy="0" ixz="0" iyy="0.07292" iyz="0" izz="0.0125"/>
    </inertial>
  </link>
  <link name="cp7_link3">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00625" ixy="0" ixz="0" iyy="0.00625" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="cp7_link3_twisted">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0046875" ixy="0" ixz="0" iyy="0.0046875" iyz="0" izz="0.00375"/>
    </inertial>
  </link>
  <link name="cp7_link4">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0041667" ixy="0" ixz="0" iyy="0.0041667" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="cp7_link5">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.003125" ixy="0" ixz="0" iyy="0.003125" iyz="0" izz="0.00375"/>
    </inertial>
  </link>
  <link name="cp7_link6">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001458" ixy="0" ixz="0" iyy="0.001458" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <link name="cp7_link7">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000729" ixy="0" ixz="0" iyy="0.000729" iyz="0" izz="0.00125"/>
    </inertial>
  </link>
  <link name="cp7_tool">
    <inertial>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000198" ixy="0" ixz="0" iyy="0.000198" iyz="0" izz="0.00027"/>
    </inertial>
  </link>
  <joint name="cp7_joint1" type="revolute">
    <parent link="cp7_base"/>
    <child link="cp7_link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="1.5" effort="150"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_joint2" type="revolute">
    <parent link="cp7_link1"/>
    <child link="cp7_link2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="1.5" effort="150"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_joint3" type="revolute">
    <parent link="cp7_link2"/>
    <child link="cp7_link3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="2.0" effort="80"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_forearm_twist" type="fixed">
    <parent link="cp7_link3"/>
    <child link="cp7_link3_twisted"/>
    <origin xyz="0 0 0.15" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="cp7_joint4" type="revolute">
    <parent link="cp7_link3_twisted"/>
    <child link="cp7_link4"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="2.0" effort="60"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_joint5" type="revolute">
    <parent link="cp7_link4"/>
    <child link="cp7_link5"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="2.5" effort="25"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_joint6" type="revolute">
    <parent link="cp7_link5"/>
    <child link="cp7_link6"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="2.5" effort="25"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_joint7" type="revolute">
    <parent link="cp7_link6"/>
    <child link="cp7_link7"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="2.5" effort="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <joint name="cp7_tool_joint" type="fixed">
    <parent link="cp7_link7"/>
    <child link="cp7_tool"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
</robot>
