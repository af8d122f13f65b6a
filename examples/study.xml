<?xml version="1.0" encoding="UTF-8"?>
<!-- The seed's comparison on the shared data (docs/file-formats.md, "Study file"):
     GC5 "PS" (1-DoF Rajagopal knee; in vivo eTibia for ss1 and ss3) and GC6 "DM" bouncy
     (12-DoF lenhart2015 knee). Paths are relative to root (the shared data folder beside this
     repository; the root option of myoknee study replaces it), ./ and ../ paths to this file's folder.
       run: myoknee study examples/study.xml, out study-out -->
<Study name="gc5-ps-and-gc6-dm-bouncy" root="../../shared/data">
  <Variant name="so_1dof" solver="static_optimization"/>
  <Variant name="emg_assisted_1dof" solver="emg_assisted" coordinates="hip_flexion_l knee_angle_l ankle_angle_l"/>
  <Variant name="emg_assisted_1dof_calibrated" solver="emg_assisted" calibrated="true" coordinates="hip_flexion_l knee_angle_l ankle_angle_l"/>
  <Variant name="comak_12dof" solver="comak" step="0.01"/>
  <Variant name="emg_assisted_comak_12dof" solver="comak" step="0.01" emg_weight="1" electromechanical_delay="0"/>
  <Variant name="emg_assisted_comak_12dof_calibrated" solver="comak" step="0.01" emg_weight="1" electromechanical_delay="0"
           calibrated="true" activation_dynamics="true" muscle_force="rigid_tendon"/>

  <Subject name="ps" model="ps/models/GC5.osim" emg_map="./ps_emg_map.csv" body_weight="735.75"
           knee_joint="walker_knee_l" moment_coordinates="hip_flexion_l knee_angle_l ankle_angle_l"
           variants="so_1dof emg_assisted_1dof emg_assisted_1dof_calibrated" calibration_trials="ss1 ss3">
    <Trial name="ss1" coordinates="ps/ik/PS_ngait_og_ss1_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss1_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss1_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss1.c3d" c3d_frame_at_zero="618">
      <ContactReference file="ps/etibia/PS_ngait_og_ss1_etibia.sto" alignment="percent"/>
    </Trial>
    <Trial name="ss3" coordinates="ps/ik/PS_ngait_og_ss3_kinematics.mot"
           external_loads="ps/grf/PS_ngait_og_ss3_External_Forces.xml" grf="ps/grf/PS_ngait_og_ss3_kinetics.mot"
           emg="ps/c3d/PS_ngait_og_ss3.c3d" c3d_frame_at_zero="513">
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

  <Subject name="dm" model="dm-bouncy/model/P1_lenhart2015.osim" reserves="dm-bouncy/model/lenhart2015_reserve_actuators.xml"
           emg_map="dm-bouncy/trial/emg_to_muscle_map.csv" body_weight="686.5" knee_joint="knee_r"
           tibiofemoral_contact="tf_contact_Med tf_contact_Lat"
           variants="comak_12dof emg_assisted_comak_12dof emg_assisted_comak_12dof_calibrated" calibration_trials="bouncy1"
           calibration_dofs="hip_flex_r hip_add_r hip_rot_r knee_flex_r ankle_flex_r">
    <Trial name="bouncy1" coordinates="dm-bouncy/trial/DM_bouncy1_1_IK.mot"
           external_loads="dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml" emg="dm-bouncy/trial/DM_bouncy1_1_emg.sto"
           start="0" end="0.8"/>
  </Subject>
</Study>
