<?xml version="1.0" encoding="UTF-8"?>
<!-- The seed's five models on GC6 "DM" (issue 25 item 5; docs/validation.md, "The DM study"):
     calibrated and uncalibrated EMG-assisted COMAK and static-optimisation COMAK on the 12-DoF
     DM.osim; calibrated and uncalibrated EMG-assisted and static optimisation on its 1-DoF knee
     (couple-knee from passive flexion). Overground gait og1, og3, og4, og5, og6 (in vivo F_total
     for og1 and og3 in the shared data), the right stance from the right foot's plates; and bouncy1
     (dm-bouncy's IK of P1_lenhart2015, the same coordinate names; its right plates stay loaded over
     the whole file, so its window is upstream's COMAK window, 0-0.8 s).
     The ./inputs/ files are made by scripts/dm_study, which copies this file beside them and runs
       scripts/dm_study OUT      (then myoknee study, stats and report on OUT/dm_study.xml)
     Calibration: og1 + og3 (the seed's Eq. 1 with the contact terms, 5 DoFs); the 12-DoF loop's
     contact terms from the 1-DoF knee's reaction (calibration_contact_model): in DM.osim with the
     secondary kinematics prescribed the quadriceps pull the patella, whose joint hands it to the
     femur, so the 12-DoF knee_r reaction does not see them; the 1-DoF knee carries them to the
     tibia along the patellar tendon. -->
<Study name="gc6-dm-five-models" root="../../shared/data">
  <!-- 12-DoF: the seed's muscle (rigid tendon, Millard FLV, no passive force, activation dynamics), β = 1 with EMG -->
  <Variant name="emg_assisted_comak_12dof_calibrated" solver="comak" step="0.01" emg_weight="1" electromechanical_delay="0"
           muscle_model="seed" calibrated="true"/>
  <Variant name="emg_assisted_comak_12dof" solver="comak" step="0.01" emg_weight="1" electromechanical_delay="0" muscle_model="seed"/>
  <Variant name="so_comak_12dof" solver="comak" step="0.01" muscle_model="seed"/>
  <!-- 1-DoF: CEINMS's EMG-assisted muscle (elastic tendon, passive force: the seed's §2.3), SO with the seed's rigid tendon -->
  <Variant name="emg_assisted_1dof_calibrated" solver="emg_assisted" model="1dof" calibrated="true"
           coordinates="hip_flex_r hip_add_r hip_rot_r knee_flex_r ankle_flex_r"/>
  <Variant name="emg_assisted_1dof" solver="emg_assisted" model="1dof" coordinates="hip_flex_r hip_add_r hip_rot_r knee_flex_r ankle_flex_r"/>
  <Variant name="so_1dof" solver="static_optimization" model="1dof" muscle_model="seed"/>

  <Subject name="dm" model="dm/DM.osim" reserves="dm/DM_reserve_actuators.xml" emg_map="dm-bouncy/trial/emg_to_muscle_map.csv"
           body_weight="686.27" knee_joint="knee_r" tibiofemoral_contact="knee_contact"
           moment_coordinates="hip_flex_r hip_add_r hip_rot_r knee_flex_r ankle_flex_r"
           calibration_trials="og1 og3" calibration_contact_model="1dof" calibration_dofs="hip_flex_r hip_add_r hip_rot_r knee_flex_r ankle_flex_r">
    <Model name="1dof" file="./inputs/DM_1dof.osim" reserves="./inputs/DM_1dof_reserves.xml"/>
    <Trial name="og1" coordinates="./inputs/og1_ik.mot" external_loads="dm/trials/DM_ngait_og1_external_loads.xml"
           emg="dm/trials/DM_ngait_og1_emg.sto" window="stance">
      <ContactReference file="dm/etibia/DM_ngait_og1_etibia.sto" alignment="time" medial="" lateral=""/>
    </Trial>
    <Trial name="og3" coordinates="./inputs/og3_ik.mot" external_loads="dm/trials/DM_ngait_og3_external_loads.xml"
           emg="dm/trials/DM_ngait_og3_emg.sto" window="stance">
      <ContactReference file="dm/etibia/DM_ngait_og3_etibia.sto" alignment="time" medial="" lateral=""/>
    </Trial>
    <Trial name="og4" coordinates="./inputs/og4_ik.mot" external_loads="dm/trials/DM_ngait_og4_external_loads.xml"
           emg="dm/trials/DM_ngait_og4_emg.sto" window="stance"/>
    <Trial name="og5" coordinates="./inputs/og5_ik.mot" external_loads="dm/trials/DM_ngait_og5_external_loads.xml"
           emg="dm/trials/DM_ngait_og5_emg.sto" window="stance"/>
    <Trial name="og6" coordinates="./inputs/og6_ik.mot" external_loads="dm/trials/DM_ngait_og6_external_loads.xml"
           emg="dm/trials/DM_ngait_og6_emg.sto" window="stance"/>
    <Trial name="bouncy1" coordinates="dm-bouncy/trial/DM_bouncy1_1_IK.mot" external_loads="dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"
           emg="dm-bouncy/trial/DM_bouncy1_1_emg.sto" start="0" end="0.8"/>
  </Subject>
</Study>
