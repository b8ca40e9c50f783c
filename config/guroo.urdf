<?xml version="1.0"?>
<!-- GuRoo humanoid (1.2 m, 35 kg): masses, lengths and inertias are documented in docs/guroo-model.md. -->
<robot name="guroo">
  <link name="world"/>
  <joint name="base_free" type="floating">
    <parent link="world"/>
    <child link="pelvis"/>
  </joint>
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="5.5"/>
      <inertia ixx="0.0287833" ixy="0" ixz="0" iyy="0.0155833" iyz="0" izz="0.0311667"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.14 0.22 0.12"/></geometry></visual>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.065 -0.06"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="6.9"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03"/>
      <mass value="0.7"/>
      <inertia ixx="0.00042" ixy="0" ixz="0" iyy="0.000583333" iyz="0" izz="0.000583333"/>
    </inertial>
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.08 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.06"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.6" effort="30" velocity="6.9"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000833333" ixy="0" ixz="0" iyy="0.000833333" iyz="0" izz="0.00106667"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.06"/></geometry></visual>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="1.6" effort="30" velocity="6.9"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.12"/>
      <mass value="2.6"/>
      <inertia ixx="0.0199767" ixy="0" ixz="0" iyy="0.0199767" iyz="0" izz="0.00351"/>
    </inertial>
    <visual><origin xyz="0 0 -0.145"/><geometry><box size="0.09 0.09 0.29"/></geometry></visual>
  </link>
  <joint name="l_knee_pitch" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.29"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="30" velocity="6.9"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.13"/>
      <mass value="1.9"/>
      <inertia ixx="0.0152633" ixy="0" ixz="0" iyy="0.0152633" iyz="0" izz="0.00202667"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><box size="0.08 0.08 0.3"/></geometry></visual>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="0.9" effort="30" velocity="6.9"/>
  </joint>
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="30" velocity="6.9"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.02 0 -0.045"/>
      <mass value="0.9"/>
      <inertia ixx="0.000675" ixy="0" ixz="0" iyy="0.002235" iyz="0" izz="0.002775"/>
    </inertial>
    <visual><origin xyz="0.03 0 -0.055"/><geometry><box size="0.17 0.09 0.03"/></geometry></visual>
    <collision><origin xyz="0.11 0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="0.11 -0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="-0.05 0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="-0.05 -0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.065 -0.06"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="6.9"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03"/>
      <mass value="0.7"/>
      <inertia ixx="0.00042" ixy="0" ixz="0" iyy="0.000583333" iyz="0" izz="0.000583333"/>
    </inertial>
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.08 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.06"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.4" upper="0.6" effort="30" velocity="6.9"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000833333" ixy="0" ixz="0" iyy="0.000833333" iyz="0" izz="0.00106667"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.06"/></geometry></visual>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="1.6" effort="30" velocity="6.9"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.12"/>
      <mass value="2.6"/>
      <inertia ixx="0.0199767" ixy="0" ixz="0" iyy="0.0199767" iyz="0" izz="0.00351"/>
    </inertial>
    <visual><origin xyz="0 0 -0.145"/><geometry><box size="0.09 0.09 0.29"/></geometry></visual>
  </link>
  <joint name="r_knee_pitch" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.29"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="30" velocity="6.9"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.13"/>
      <mass value="1.9"/>
      <inertia ixx="0.0152633" ixy="0" ixz="0" iyy="0.0152633" iyz="0" izz="0.00202667"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><box size="0.08 0.08 0.3"/></geometry></visual>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="0.9" effort="30" velocity="6.9"/>
  </joint>
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="30" velocity="6.9"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.02 0 -0.045"/>
      <mass value="0.9"/>
      <inertia ixx="0.000675" ixy="0" ixz="0" iyy="0.002235" iyz="0" izz="0.002775"/>
    </inertial>
    <visual><origin xyz="0.03 0 -0.055"/><geometry><box size="0.17 0.09 0.03"/></geometry></visual>
    <collision><origin xyz="0.11 0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="0.11 -0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="-0.05 0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="-0.05 -0.04 -0.06"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="spine_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="spine_yaw_link"/>
    <origin xyz="0 0 0.06"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="6.9"/>
  </joint>
  <link name="spine_yaw_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.00036"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="spine_pitch" type="revolute">
    <parent link="spine_yaw_link"/>
    <child link="spine_pitch_link"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="0.8" effort="30" velocity="6.9"/>
  </joint>
  <link name="spine_pitch_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.00036"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="spine_roll" type="revolute">
    <parent link="spine_pitch_link"/>
    <child link="chest"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="30" velocity="6.9"/>
  </joint>
  <link name="chest">
    <inertial>
      <origin xyz="0 0 0.14"/>
      <mass value="8.5"/>
      <inertia ixx="0.0957667" ixy="0" ixz="0" iyy="0.0617667" iyz="0" izz="0.0617667"/>
    </inertial>
    <visual><origin xyz="0 0 0.15"/><geometry><box size="0.14 0.26 0.26"/></geometry></visual>
  </link>
  <joint name="neck_fixed" type="fixed">
    <parent link="chest"/>
    <child link="head"/>
    <origin xyz="0 0 0.3"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.002744" ixy="0" ixz="0" iyy="0.002744" iyz="0" izz="0.002744"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><sphere radius="0.07"/></geometry></visual>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="chest"/>
    <child link="l_shoulder_link"/>
    <origin xyz="0 0.16 0.24"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="2.5" effort="6" velocity="6"/>
  </joint>
  <link name="l_shoulder_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000145833" ixy="0" ixz="0" iyy="0.000145833" iyz="0" izz="0.000145833"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.6" effort="6" velocity="6"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.09"/>
      <mass value="0.7"/>
      <inertia ixx="0.00231583" ixy="0" ixz="0" iyy="0.00231583" iyz="0" izz="0.00042"/>
    </inertial>
    <visual><origin xyz="0 0 -0.095"/><geometry><box size="0.06 0.06 0.19"/></geometry></visual>
  </link>
  <joint name="l_elbow_pitch" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.19"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="6" velocity="6"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.09"/>
      <mass value="0.5"/>
      <inertia ixx="0.00145417" ixy="0" ixz="0" iyy="0.00145417" iyz="0" izz="0.000208333"/>
    </inertial>
    <visual><origin xyz="0 0 -0.09"/><geometry><box size="0.05 0.05 0.18"/></geometry></visual>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="chest"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.16 0.24"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="2.5" effort="6" velocity="6"/>
  </joint>
  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000145833" ixy="0" ixz="0" iyy="0.000145833" iyz="0" izz="0.000145833"/>
    </inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.2" upper="1.6" effort="6" velocity="6"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.09"/>
      <mass value="0.7"/>
      <inertia ixx="0.00231583" ixy="0" ixz="0" iyy="0.00231583" iyz="0" izz="0.00042"/>
    </inertial>
    <visual><origin xyz="0 0 -0.095"/><geometry><box size="0.06 0.06 0.19"/></geometry></visual>
  </link>
  <joint name="r_elbow_pitch" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.19"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="6" velocity="6"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.09"/>
      <mass value="0.5"/>
      <inertia ixx="0.00145417" ixy="0" ixz="0" iyy="0.00145417" iyz="0" izz="0.000208333"/>
    </inertial>
    <visual><origin xyz="0 0 -0.09"/><geometry><box size="0.05 0.05 0.18"/></geometry></visual>
  </link>
</robot>
