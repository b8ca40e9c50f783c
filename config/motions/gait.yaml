# Walking forward (docs/motions.md, "Gait"): 0.08 m steps of 0.7 s, the centre of mass from ZMP
# preview, the legs' joints by inverse kinematics on the config's hal.urdf, the arms held as in the
# crouch's rest. A cycle is a stride of two steps, from the middle of a double support (the right
# foot ahead) to the next; the lead-in walks into it from standing, the stop steps out of it.
shape: gait
step_length_m: 0.08
step_width_m: 0.13
step_period_s: 0.7
double_support: 0.2
lift_m: 0.03
pelvis_height_m: 0.765
start_strides: 2
hold_deg: {l_shoulder_pitch: 17, r_shoulder_pitch: 17, l_elbow_pitch: 73, r_elbow_pitch: 73}
# In the stop's hold the proportional ankles (ki 0) stand 1-1.5 deg short of their set-points and
# the body leans back on them: the hold's integral brings them back before a restart walks.
hold_integral_per_s: {l_ankle_pitch: 3, r_ankle_pitch: 3}
