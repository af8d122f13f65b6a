<?xml version="1.0" encoding="UTF-8"?>
<!-- The seed's five models on GC5 "PS" (issue 26 item 4; docs/file-formats.md, "Study file"): SO and
     calibrated EMG-assisted on GC5.osim's 1-DoF knee (walker_knee_l's reaction split as today), and
     SO (COMAK), EMG-assisted and calibrated EMG-assisted on GC5_12dof's 12-DoF left knee (its
     articular contact split by the insert's compartments), calibrated on ss1 + ss3, scored against
     the in vivo eTibia of ss1 and ss3. ./ps_12dof/ is what examples/ps_study.sh makes first
     (scripts/make_gc5_12dof, then COMAK IK of every trial); the side of the 12-DoF knee comes from
     the model (knee_l). Paths are relative to root (the shared data beside this repository).
       run: examples/ps_study.sh [OUT] -->
<Study name="gc5-ps-five-models" root="../../shared/data">
  <Variant name="so_1dof" solver="static_optimization"/>
  <Variant name="emg_assisted_1dof_calibrated" solver="emg_assisted" calibrated="true" coordinates="hip_flexion_l knee_angle_l ankle_angle_l"/>
  <Variant name="so_12dof" solver="comak" step="0.01"
           coordinates="hip_flexion_l hip_adduction_l hip_rotation_l knee_flex_l ankle_angle_l"/>
  <Variant name="emg_assisted_12dof" solver="comak" step="0.01" emg_weight="1" electromechanical_delay="0"
           coordinates="hip_flexion_l hip_adduction_l hip_rotation_l knee_flex_l ankle_angle_l"/>
  <Variant name="emg_assisted_12dof_calibrated" solver="comak" step="0.01" emg_weight="1" electromechanical_delay="0"
           calibrated="true" activation_dynamics="true" muscle_force="rigid_tendon"
           coordinates="hip_flexion_l hip_adduction_l hip_rotation_l knee_flex_l ankle_angle_l"/>

  <Subject name="ps" model="ps/models/GC5.osim" emg_map="./ps_emg_map.csv" body_weight="735.75"
           knee_joint="walker_knee_l" moment_coordinates="hip_flexion_l knee_angle_l ankle_angle_l"
           variants="so_1dof emg_assisted_1dof_calibrated" calibration_trials="ss1 ss3">
    <Trial name="ss1" coordinates="ps/ik/PS_ngait_og_ss1_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss1_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss1_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss1.c3d" c3d_frame_at_zero="618"
      <ContactReference file="ps/etibia/PS_ngait_og_ss1_etibia.sto" alignment="percent"/>
    </Trial>
    <Trial name="ss3" coordinates="ps/ik/PS_ngait_og_ss3_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss3_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss3_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss3.c3d" c3d_frame_at_zero="513"
      <ContactReference file="ps/etibia/PS_ngait_og_ss3_etibia.sto" alignment="percent"/>
    </Trial>
    <Trial name="ss8" coordinates="ps/ik/PS_ngait_og_ss8_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss8_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss8_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss8.c3d" c3d_frame_at_zero="378"/>
    <Trial name="ss9" coordinates="ps/ik/PS_ngait_og_ss9_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss9_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss9_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss9.c3d" c3d_frame_at_zero="505"/>
    <Trial name="ss11" coordinates="ps/ik/PS_ngait_og_ss11_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss11_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss11_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss11.c3d" c3d_frame_at_zero="734"/>
  </Subject>

  <Subject name="ps_12dof" model="./ps_12dof/GC5_12dof.osim" emg_map="./ps_emg_map.csv" body_weight="735.75"
           knee_joint="knee_l" tibiofemoral_contact="knee_contact" moment_coordinates="hip_flexion_l knee_flex_l ankle_angle_l"
           variants="so_12dof emg_assisted_12dof emg_assisted_12dof_calibrated" calibration_trials="ss1 ss3"
           calibration_dofs="hip_flexion_l hip_adduction_l hip_rotation_l knee_flex_l ankle_angle_l">
    <Trial name="ss1" coordinates="./ps_12dof/ik/ss1_ik.mot"
           external_loads="ps/grf/PS_ngait_og_ss1_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss1_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss1.c3d" c3d_frame_at_zero="618"
      <ContactReference file="ps/etibia/PS_ngait_og_ss1_etibia.sto" alignment="percent"/>
    </Trial>
    <Trial name="ss3" coordinates="./ps_12dof/ik/ss3_ik.mot"
           external_loads="ps/grf/PS_ngait_og_ss3_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss3_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss3.c3d" c3d_frame_at_zero="513"
      <ContactReference file="ps/etibia/PS_ngait_og_ss3_etibia.sto" alignment="percent"/>
    </Trial>
    <Trial name="ss8" coordinates="./ps_12dof/ik/ss8_ik.mot"
           external_loads="ps/grf/PS_ngait_og_ss8_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss8_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss8.c3d" c3d_frame_at_zero="378"/>
    <Trial name="ss9" coordinates="./ps_12dof/ik/ss9_ik.mot"
           external_loads="ps/grf/PS_ngait_og_ss9_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss9_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss9.c3d" c3d_frame_at_zero="505"/>
    <Trial name="ss11" coordinates="./ps_12dof/ik/ss11_ik.mot"
           external_loads="ps/grf/PS_ngait_og_ss11_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss11_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss11.c3d" c3d_frame_at_zero="734"/>
  </Subject>
</Study>
