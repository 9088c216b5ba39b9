<?xml version="1.0"?>
<!-- A 7-DoF arm under a tilted-rotor hexarotor, written as a URDF the way CAD exporters and
     ROS packages write them: rpy joint origins, axes along +-x, +-y, +-z and one oblique,
     products of inertia, the base link's centre of mass off its frame, links fixed to the
     base (battery, arm mount) and to the last link (gripper, the massless tool frame), and
     propellers on continuous joints that skyarm holds at zero (they are not on the chain).
     Visuals, collisions, materials, transmissions and gazebo tags are there and ignored. -->
<robot name="tilthex_arm7_urdf">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0.004 -0.002 0.012" rpy="0 0 0.2"/>
      <mass value="2.1"/>
      <inertia ixx="0.0118" ixy="0.0002" ixz="-0.0001" iyy="0.0121" iyz="0.00015" izz="0.0205"/>
    </inertial>
    <visual><geometry><mesh filename="package://hexarotor/meshes/frame.dae"/></geometry><material name="grey"/></visual>
    <collision><geometry><cylinder radius="0.45" length="0.1"/></geometry></collision>
  </link>

  <link name="battery">
    <inertial>
      <mass value="0.45"/>
      <inertia ixx="0.00035" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0011"/>
    </inertial>
  </link>
  <joint name="battery_mount" type="fixed">
    <parent link="base_link"/>
    <child link="battery"/>
    <origin xyz="-0.01 0.0 0.045" rpy="0 0 0.05"/>
  </joint>

  <link name="arm_mount"/>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_mount"/>
    <!-- the arm hangs down: z of the mount along -z of the base -->
    <origin xyz="0.03 0.0 -0.07" rpy="3.141592653589793 0 0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0.002 0.03" rpy="0 0 0"/>
      <mass value="0.11"/>
      <inertia ixx="6.0e-5" ixy="1.0e-6" ixz="0" iyy="6.2e-5" iyz="-2.0e-6" izz="2.5e-5"/>
    </inertial>
    <visual><geometry><cylinder radius="0.02" length="0.06"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="arm_mount"/>
    <child link="link1"/>
    <origin xyz="0 0 0.015" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="3" velocity="3"/>
    <dynamics damping="0.002" friction="0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.1e-4" ixy="0" ixz="2.0e-6" iyy="1.1e-4" iyz="0" izz="1.5e-5"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="3" velocity="3"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.001 0 0.04" rpy="0.1 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="5.0e-5" ixy="0" ixz="0" iyy="5.2e-5" iyz="0" izz="1.0e-5"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.11" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="2" velocity="3"/>
  </joint>

  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="5.5e-5" ixy="0" ixz="0" iyy="5.5e-5" iyz="1.0e-6" izz="8.0e-6"/>
    </inertial>
  </link>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0" upper="2.0" effort="2" velocity="3"/>
  </joint>

  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="5.0e-6"/>
    </inertial>
  </link>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.09" rpy="0 0.2 0"/>
    <!-- an oblique axis (a wrist built at an angle) -->
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.9" upper="2.9" effort="1" velocity="4"/>
  </joint>

  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.0e-5" iyz="0" izz="4.0e-6"/>
    </inertial>
  </link>
  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.0" upper="2.0" effort="1" velocity="4"/>
  </joint>

  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="4.0e-6" ixy="0" ixz="0" iyy="4.0e-6" iyz="0" izz="3.0e-6"/>
    </inertial>
  </link>
  <joint name="j7" type="continuous">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.2e-5" iyz="0" izz="8.0e-6"/>
    </inertial>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="link7"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>

  <link name="tool0"/>
  <joint name="tool_frame" type="fixed">
    <parent link="gripper"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>

  <!-- propellers: continuous joints off the chain, held at zero -->
  <link name="prop1"><inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="4e-6"/></inertial></link>
  <joint name="prop1_spin" type="continuous"><parent link="base_link"/><child link="prop1"/><origin xyz="0.39 0 0.03"/><axis xyz="0 0 1"/></joint>
  <link name="prop2"><inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="4e-6"/></inertial></link>
  <joint name="prop2_spin" type="continuous"><parent link="base_link"/><child link="prop2"/><origin xyz="0.195 0.33775 0.03"/><axis xyz="0 0 1"/></joint>
  <link name="prop3"><inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="4e-6"/></inertial></link>
  <joint name="prop3_spin" type="continuous"><parent link="base_link"/><child link="prop3"/><origin xyz="-0.195 0.33775 0.03"/><axis xyz="0 0 1"/></joint>
  <link name="prop4"><inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="4e-6"/></inertial></link>
  <joint name="prop4_spin" type="continuous"><parent link="base_link"/><child link="prop4"/><origin xyz="-0.39 0 0.03"/><axis xyz="0 0 1"/></joint>
  <link name="prop5"><inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="4e-6"/></inertial></link>
  <joint name="prop5_spin" type="continuous"><parent link="base_link"/><child link="prop5"/><origin xyz="-0.195 -0.33775 0.03"/><axis xyz="0 0 1"/></joint>
  <link name="prop6"><inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="4e-6"/></inertial></link>
  <joint name="prop6_spin" type="continuous"><parent link="base_link"/><child link="prop6"/><origin xyz="0.195 -0.33775 0.03"/><axis xyz="0 0 1"/></joint>

  <transmission name="j1_trans"><type>transmission_interface/SimpleTransmission</type><joint name="j1"/></transmission>
  <gazebo reference="base_link"><material>Gazebo/Grey</material></gazebo>
</robot>
