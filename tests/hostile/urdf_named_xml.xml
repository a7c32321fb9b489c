<robot name="x">
<link name="a"/><link name="b"><inertial><mass value="1e-6"/><inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="-3.5e-8"/></inertial></link>
<link name="c"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="j.0" type="fixed"><parent link="a"/><child link="b"/></joint>
<joint name="j.1" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>
