// The study files of tests on PS's trials (data/ps): a <Trial> of PS_ngait_og_<t> and a study of
// two variants (so_1dof, emg_assisted_1dof) on PS's left leg, for the study file's reader tests
// (test_io_study_file.cpp) and the study runner's (test_study_study_runner.cpp).
#pragma once

#include <string>

namespace myoknee::test {

inline std::string psTrial(const std::string& t, int frameAtZero, const std::string& window, bool reference) {
  std::string s = "    <Trial name=\"" + t + "\" coordinates=\"ps/ik/PS_ngait_og_" + t + "_kinematics.mot\" external_loads=\"ps/grf/PS_ngait_og_" + t +
                  "_External_Forces.xml\" grf=\"ps/grf/PS_ngait_og_" + t + "_kinetics.mot\" emg=\"ps/c3d/PS_ngait_og_" + t +
                  ".c3d\" c3d_frame_at_zero=\"" + std::to_string(frameAtZero) + "\" " + window;
  if (!reference) return s + "/>\n";
  return s + ">\n      <ContactReference file=\"ps/etibia/PS_ngait_og_" + t + "_etibia.sto\"/>\n    </Trial>\n";
}

/// `emgAttributes`: more attributes of the EMG-assisted variant (e.g. max_iterations="3", whose
/// frames then stop at the iteration limit: a run with unconverged frames for the tests of how
/// such a run is reported).
inline std::string psStudy(const std::string& trials, const std::string& variants, const std::string& root, const std::string& emgAttributes = "") {
  return "<Study name=\"test\" root=\"" + root + "\">\n"
         "  <Variant name=\"so_1dof\" solver=\"static_optimization\"/>\n"
         "  <Variant name=\"emg_assisted_1dof\" solver=\"emg_assisted\" coordinates=\"hip_flexion_l knee_angle_l ankle_angle_l\" " +
         emgAttributes + "/>\n"
         "  <Subject name=\"ps\" model=\"ps/models/GC5.osim\" emg_map=\"" + std::string(MYOKNEE_SOURCE_DIR) +
         "/examples/ps_emg_map.csv\" body_weight=\"735.75\" knee_joint=\"walker_knee_l\" moment_coordinates=\"hip_flexion_l knee_angle_l "
         "ankle_angle_l\" variants=\"" + variants + "\">\n" + trials + "  </Subject>\n</Study>\n";
}

}  // namespace myoknee::test
