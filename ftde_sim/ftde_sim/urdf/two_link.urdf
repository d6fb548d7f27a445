<?xml version="1.0"?>
<!-- SPDX-FileCopyrightText: 2026 ftde developers -->
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- The Table 1 two-link arm of Zhang & Zhang 2020 (actual values), moving in the x-y plane.
     Point masses m1 = 0.5 kg, m2 = 1.5 kg at the link ends (r1 = 1.0 m, r2 = 0.8 m); the rotor-like
     inertias J1 = J2 = 5 kg m^2 become each link's inertia about its own mass centre (izz).
     (ixx = iyy = izz/2 keeps the tensor physical; they do not act in planar motion.)
     A rigid link cannot reproduce J2 exactly: eq. (23) adds J2 to m22 only, while link 2's izz also
     adds to m11 and m12 (see ftde_sim.plants.pybullet_arm). Zero damping and friction: the only
     forces are the commanded torques and what the node adds (gravity, disturbance). -->
<robot name="ftde_two_link">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="1.0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="2.5" ixy="0" ixz="0" iyy="2.5" iyz="0" izz="5.0"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.8 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="2.5" ixy="0" ixz="0" iyy="2.5" iyz="0" izz="5.0"/>
    </inertial>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
