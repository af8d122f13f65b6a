// The catalogue of bad inputs (issue 14): every reader and every subcommand, each case made in the
// test's temporary folder from the shared data (truncated, corrupted, edited; nothing committed),
// run through the built tool, and checked for the exit code, the message (file and place) and that
// nothing was written (the case's folder holds exactly what it held before the run).
#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::readText;
using myoknee::test::runCliVector;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

struct CaseRun {
  std::vector<std::string> args;
  std::vector<std::string> pieces;  ///< every one must be in the tool's output
  int exitCode = 2;
};

struct Case {
  const char* name;
  std::function<CaseRun(const fs::path& dir)> make;
};

std::string D(const std::string& rel) { return dataPath(rel); }

const std::string kGc5 = "ps/models/GC5.osim";
const std::string kPsQ = "ps/ik/PS_ngait_og_ss1_kinematics.mot";
const std::string kPsLoads = "ps/grf/PS_ngait_og_ss1_External_Forces.xml";
const std::string kPsGrf = "ps/grf/PS_ngait_og_ss1_kinetics.mot";
const std::string kPsTrc = "ps/trc/PS_ngait_og_ss1.trc";
const std::string kPsC3d = "ps/c3d/PS_ngait_og_ss1.c3d";
const std::string kDm = "dm-bouncy/model/P1_lenhart2015.osim";
const std::string kDmReserves = "dm-bouncy/model/lenhart2015_reserve_actuators.xml";
const std::string kDmQ = "dm-bouncy/trial/DM_bouncy1_1_IK.mot";
const std::string kDmEmg = "dm-bouncy/trial/DM_bouncy1_1_emg.sto";
const std::string kDmMap = "dm-bouncy/trial/emg_to_muscle_map.csv";
const std::string kDmComakSettings = "dm-bouncy/reference-comak/inputs/comak_settings.xml";
const std::string kJamModel = "jam-walking/model/lenhart2015.osim";
const std::string kJamTrc = "jam-walking/motion/overground_17.trc";
const std::string kJamFunctions = "jam-walking/reference/results/comak-inverse-kinematics/secondary_coordinate_constraint_functions.xml";
const std::string kCeinms = "ceinms/reference-calibration/";

/// A study of dm-bouncy's bouncy1 with one COMAK variant on the settings file `settings`.
std::string comakSettingsStudy(const std::string& settings) {
  return "<Study name=\"s\" root=\"" + dataPath("") + "\">\n"
         "  <Variant name=\"comak_jam\" solver=\"comak\" comak_settings=\"" + settings + "\"/>\n"
         "  <Subject name=\"dm\" model=\"" + kDm + "\" reserves=\"" + kDmReserves + "\" body_weight=\"686.5\" knee_joint=\"knee_r\"\n"
         "           tibiofemoral_contact=\"tf_contact_Med tf_contact_Lat\">\n"
         "    <Trial name=\"bouncy1\" coordinates=\"" + kDmQ + "\" start=\"0\" end=\"0.03\"/>\n"
         "  </Subject>\n</Study>\n";
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == '\n') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string join(const std::vector<std::string>& ls, size_t n) {
  std::string out;
  for (size_t i = 0; i < n && i < ls.size(); ++i) out += ls[i] + "\n";
  return out;
}

/// Index of the label row of a .sto/.mot (the first non-blank line after endheader).
size_t labelRow(const std::vector<std::string>& ls) {
  size_t i = 0;
  while (i < ls.size() && ls[i].rfind("endheader", 0) != 0) ++i;
  ++i;
  while (i < ls.size() && ls[i].find_first_not_of(" \t\r") == std::string::npos) ++i;
  return i;
}

/// A .sto/.mot with its header and only the first `rows` data rows (nRows made consistent).
std::string stoRows(const std::string& rel, size_t rows) {
  const auto ls = lines(readText(D(rel)));
  const std::string text = join(ls, labelRow(ls) + 1 + rows);
  return std::regex_replace(text, std::regex("nRows=[0-9]+"), "nRows=" + std::to_string(rows));
}

/// A .sto/.mot with the value of column `label` in data row `row` (0-based) replaced by `value`.
std::string stoWithValue(const std::string& rel, const std::string& label, size_t row, const std::string& value) {
  auto ls = lines(readText(D(rel)));
  const size_t lr = labelRow(ls);
  auto split = [](const std::string& s) {
    std::vector<std::string> f;
    std::string cur;
    for (char c : s) {
      if (c == '\t' || c == ' ') {
        if (!cur.empty()) f.push_back(cur);
        cur.clear();
      } else if (c != '\r') {
        cur += c;
      }
    }
    if (!cur.empty()) f.push_back(cur);
    return f;
  };
  const auto labels = split(ls[lr]);
  size_t col = 0;
  while (col < labels.size() && labels[col] != label) ++col;
  EXPECT_LT(col, labels.size()) << label << " not in " << rel;
  auto fields = split(ls[lr + 1 + row]);
  fields[col] = value;
  std::string joined;
  for (size_t i = 0; i < fields.size(); ++i) joined += (i ? "\t" : "") + fields[i];
  ls[lr + 1 + row] = joined;
  return join(ls, ls.size());
}

std::string replaceFirst(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not found";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string put(const fs::path& dir, const std::string& name, const std::string& content) {
  writeText(dir / name, content);
  return (dir / name).string();
}

/// A copy of the dm-bouncy model in `dir` whose Geometry folder links the contact meshes, with
/// `mesh` (one of them) replaced by `content` under the name `newName`.
std::string dmModelWithMesh(const fs::path& dir, const std::string& mesh, const std::string& newName, const std::string& content) {
  fs::create_directories(dir / "model" / "Geometry");
  std::string osim = readText(D(kDm));
  size_t at = 0;
  while ((at = osim.find(">" + mesh + "<", at)) != std::string::npos) {
    osim.replace(at + 1, mesh.size(), newName);
    at += newName.size();
  }
  writeText(dir / "model" / "P1.osim", osim);
  for (const char* m : {"Femoral_Component.stl", "Tibial_Insert_Med.stl", "Tibial_Insert_Lat.stl",
                        "lenhart2015-R-patella-cartilage.stl", "lenhart2015-R-patella-bone.stl"})
    if (m != mesh) fs::create_symlink(D(std::string("dm-bouncy/model/Geometry/") + m), dir / "model" / "Geometry" / m);
  writeText(dir / "model" / "Geometry" / newName, content);
  return (dir / "model" / "P1.osim").string();
}

/// The ASCII STL cut right after the last complete facet in its first half (no endsolid).
std::string stlCutAfterFacet(const std::string& rel) {
  const std::string text = readText(D(rel));
  const auto at = text.rfind("endfacet", text.size() / 2);
  return text.substr(0, text.find('\n', at) + 1);
}

/// An IKTaskSet tracking every marker of the .trc (weight 1) plus the given coordinate tasks.
std::string taskSet(const std::string& trcRel, const std::string& coordinateTasks) {
  const auto ls = lines(readText(D(trcRel)));
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"30000\">\n<IKTaskSet name=\"tasks\">\n<objects>\n";
  std::string cur;
  std::vector<std::string> names;
  for (char c : ls[3] + "\t") {
    if (c == '\t') {
      if (!cur.empty() && cur != "Frame#" && cur != "Time") names.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  for (const auto& n : names) xml += "<IKMarkerTask name=\"" + n + "\"><apply>true</apply><weight>1</weight></IKMarkerTask>\n";
  return xml + coordinateTasks + "</objects>\n</IKTaskSet>\n</OpenSimDocument>\n";
}

/// `line` with its tab-separated field `k` (0-based) replaced by `value`.
std::string setField(const std::string& line, size_t k, const std::string& value) {
  size_t start = 0;
  for (size_t i = 0; i < k; ++i) start = line.find('\t', start) + 1;
  const size_t end = line.find('\t', start);
  return line.substr(0, start) + value + (end == std::string::npos ? "" : line.substr(end));
}

/// A .trc keeping only the first `keep` markers (header counts made consistent).
std::string trcFirstMarkers(const std::string& rel, int keep) {
  auto ls = lines(readText(D(rel)));
  auto cut = [](const std::string& s, size_t fields) {
    size_t n = 0, i = 0;
    for (; i < s.size(); ++i)
      if (s[i] == '\t' && ++n == fields) break;
    return s.substr(0, i);
  };
  ls[2] = setField(ls[2], 3, std::to_string(keep));
  ls[3] = cut(ls[3], 2 + 3 * keep);
  ls[4] = cut(ls[4], 2 + 3 * keep);
  for (size_t i = 5; i < ls.size(); ++i) ls[i] = cut(ls[i], 2 + 3 * keep);
  return join(ls, ls.size());
}

/// A CEINMS calibration setup naming `subject` and `out`, with the reference excitation generator
/// and calibration XML of the shared data.
std::string calibrationSetup(const std::string& subject, const std::string& out) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ceinmsCalibration>\n  <subjectFile>" + subject +
         "</subjectFile>\n  <excitationGeneratorFile>" + D(kCeinms + "excitationGenerator.xml") +
         "</excitationGeneratorFile>\n  <calibrationFile>" + D(kCeinms + "calibration.xml") +
         "</calibrationFile>\n  <outputSubjectFile>" + out + "</outputSubjectFile>\n</ceinmsCalibration>\n";
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}


/// A study of dm-bouncy's bouncy1 (0–0.03 s) with one SO variant, under the given names; `more`
/// is added inside <Subject> after the trial (another trial).
std::string soStudy(const std::string& subject, const std::string& trial, const std::string& variant, const std::string& more = "") {
  return "<Study name=\"s\" root=\"" + dataPath("") + "\">\n"
         "  <Variant name=\"" + variant + "\" solver=\"static_optimization\"/>\n"
         "  <Subject name=\"" + subject + "\" model=\"" + kDm + "\" reserves=\"" + kDmReserves + "\" body_weight=\"686.5\" knee_joint=\"knee_r\">\n"
         "    <Trial name=\"" + trial + "\" coordinates=\"" + kDmQ + "\" start=\"0\" end=\"0.03\"/>\n" + more +
         "  </Subject>\n</Study>\n";
}

/// A study run whose --out is two folders below the case's folder, so that a name escaping it
/// ("../../x" and the like) would land inside the case folder, where the catalogue sees it.
CaseRun studyRun(const fs::path& d, const std::string& study, std::vector<std::string> pieces) {
  fs::create_directories(d / "work" / "here");
  const auto s = put(d, "study.xml", study);
  return CaseRun{{"study", s, "--out", (d / "work" / "here" / "out").string()}, cat({"myoknee study: error: " + s + ": "}, pieces)};
}

/// The dm-bouncy model copied under `dir` with its <Model name> replaced by `name` (its meshes
/// linked beside it).
std::string dmModelNamed(const fs::path& dir, const std::string& name) {
  const std::string m = dmModelWithMesh(dir, "Femoral_Component.stl", "Femoral_Component.stl", readText(D("dm-bouncy/model/Geometry/Femoral_Component.stl")));
  writeText(m, replaceFirst(readText(m), "<Model name=\"P1_lenhart2015\">", "<Model name=\"" + name + "\">"));
  return m;
}


/// The ASCII STL `rel` with every vertex coordinate multiplied by `factor` (a mesh in millimetres).
std::string stlScaled(const std::string& rel, double factor) {
  std::string out;
  for (const auto& l : lines(readText(D(rel)))) {
    const auto at = l.find("vertex");
    if (at == std::string::npos) {
      out += l + "\n";
      continue;
    }
    double x = 0, y = 0, z = 0;
    std::sscanf(l.c_str() + at + 6, "%lf %lf %lf", &x, &y, &z);
    char buf[128];
    std::snprintf(buf, sizeof buf, "vertex %.9g %.9g %.9g", factor * x, factor * y, factor * z);
    out += l.substr(0, at) + buf + "\n";
  }
  return out;
}

/// A CEINMS table (datacolumns … endheader, time first) with every time shifted by `shift` s.
std::string ceinmsShifted(const std::string& rel, double shift) {
  std::string out;
  bool data = false;
  for (const auto& l : lines(readText(D(rel)))) {
    if (!data || l.rfind("time", 0) == 0) {
      out += l + "\n";
      data = data || l.rfind("endheader", 0) == 0;
      continue;
    }
    const auto tab = l.find('\t');
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", std::stod(l.substr(0, tab)) + shift);
    out += buf + l.substr(tab) + "\n";
  }
  return out;
}

/// A CEINMS execution setup in `d` for the reference Running1 trial (open-loop), its inputData
/// naming `emg` and `torques` (the reference files when empty), writing into d/out.
std::string ceinmsSetup(const fs::path& d, const std::string& emg, const std::string& torques) {
  const std::string ref = D(kCeinms), data = ref + "data/_Running1_/";
  std::string moments;
  for (const char* dof : {"R_hip_aa", "R_hip_fe", "R_knee_fe", "R_ankle_fe"})
    moments += std::string("<momentArmsFile dofName=\"") + dof + "\">" + data + dof + "Ma.sto</momentArmsFile>";
  put(d, "inputData.xml", "<?xml version=\"1.0\"?>\n<inputData>\n  <muscleTendonLengthFile>" + data + "lmt.sto</muscleTendonLengthFile>\n  <momentArmsFiles>" +
                          moments + "</momentArmsFiles>\n  <excitationsFile>" + (emg.empty() ? data + "emg.sto" : emg) +
                          "</excitationsFile>\n  <externalTorquesFile>" + (torques.empty() ? data + "externalTorques.sto" : torques) +
                          "</externalTorquesFile>\n</inputData>\n");
  return put(d, "setup.xml", "<?xml version=\"1.0\"?>\n<ceinms>\n  <subjectFile>" + ref + "uncalibratedSubject.xml</subjectFile>\n  <inputDataFile>" +
                                 (d / "inputData.xml").string() + "</inputDataFile>\n  <executionFile>" + ref +
                                 "execution_OLoffline.xml</executionFile>\n  <excitationGeneratorFile>" + ref +
                                 "excitationGenerator.xml</excitationGeneratorFile>\n  <outputDirectory>" + (d / "out").string() +
                                 "</outputDirectory>\n</ceinms>\n");
}

/// The reference uncalibrated CEINMS subject with the first `from` replaced by `to`.
std::string ceinmsSubjectWith(const fs::path& d, const std::string& from, const std::string& to) {
  return put(d, "subject.xml", replaceFirst(readText(D(kCeinms + "uncalibratedSubject.xml")), from, to));
}

const std::vector<Case>& cases() {
  static const std::vector<Case> all = {
      // ---- names that become file or folder names (io/path_names.h): each would otherwise write
      // outside --out (two folders below the case folder; the listing check sees the case folder)
      {"study_variant_name_escapes",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "bouncy1", "../../../../x"),
                         {"Variant[@name='../../../../x'] (line 2)", "variant name '../../../../x' cannot be a file or folder name", "path separator"});
       }},
      {"study_subject_name_absolute",
       [](const fs::path& d) {
         const std::string target = (d / "abs").string();
         return studyRun(d, soStudy(target, "bouncy1", "so"), {"(line 3)", "subject name '" + target + "' cannot be a file or folder name"});
       }},
      {"study_trial_name_dot_dot",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "..", "so"), {"Trial[@name='..'] (line 4)", "trial name '..' cannot be a file or folder name", "'.' or '..'"});
       }},
      {"study_trial_name_tab",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "a&#9;b", "so"), {"Trial[@name='a\\x09b'] (line 4)", "trial name 'a\\x09b' cannot be a file or folder name", "control character"});
       }},
      {"study_variant_name_backslash",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "bouncy1", "..\\..\\x"), {"(line 2)", "variant name", "path separator"});
       }},
      {"study_variant_name_temporary",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "bouncy1", "so.tmp-1"), {"(line 2)", "variant name 'so.tmp-1' cannot be a file or folder name", "'.tmp-'"});
       }},
      {"study_subject_name_hidden",
       [](const fs::path& d) {
         return studyRun(d, soStudy(".myoknee-tmp-1", "bouncy1", "so"), {"(line 3)", "subject name '.myoknee-tmp-1'", "starts with '.'"});
       }},
      {"study_trial_name_drive",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "C:x", "so"), {"(line 4)", "trial name 'C:x'", "holds ':'"});
       }},
      {"study_trial_names_differ_in_case",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "bouncy1", "so", "    <Trial name=\"Bouncy1\" coordinates=\"" + kDmQ + "\" start=\"0\" end=\"0.03\"/>\n"),
                         {"Trial[@name='Bouncy1'] (line 5)", "differs from an earlier one only in case", "share a result folder"});
       }},
      {"study_trial_named_as_calibration_folder",
       [](const fs::path& d) {
         return studyRun(d, soStudy("dm", "Calibration", "so"), {"trial name 'Calibration' of subject dm is the name of the subject's calibration folder"});
       }},
      {"study_subject_named_as_scores_table",
       [](const fs::path& d) {
         return studyRun(d, soStudy("scores.csv", "bouncy1", "so"), {"subject name 'scores.csv' is the name of a file the study writes"});
       }},
      {"study_comak_settings_results_prefix_escapes",
       [](const fs::path& d) {
         const auto x = put(d, "settings.xml", replaceFirst(readText(D(kDmComakSettings)), "<results_prefix>walking<", "<results_prefix>../../x<"));
         return studyRun(d, comakSettingsStudy(x), {"(line 2)", x + ": /OpenSimDocument/COMAKTool/results_prefix (line 13)",
                                                    "<results_prefix> '../../x' cannot be a file or folder name"});
       }},
      {"comak_settings_results_prefix_escapes",
       [](const fs::path& d) {
         fs::create_directories(d / "work" / "here");
         const auto x = put(d, "settings.xml", replaceFirst(readText(D(kDmComakSettings)), "<results_prefix>walking<", "<results_prefix>../../x<"));
         return CaseRun{{"comak", "--settings", x, "--model", D(kDm), "--coordinates", D(kDmQ), "--out", (d / "work" / "here").string()},
                        {"myoknee comak: error: " + x + ": /OpenSimDocument/COMAKTool/results_prefix (line 13)", "'../../x' cannot be a file or folder name"}};
       }},
      {"comak_prefix_escapes",
       [](const fs::path& d) {
         fs::create_directories(d / "work" / "here");
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--prefix", "../../x", "--out", (d / "work" / "here").string()},
                        {"myoknee comak: error: --prefix: '../../x' cannot be a file or folder name: it holds a path separator"}};
       }},
      {"contact_prefix_absolute",
       [](const fs::path& d) {
         const std::string target = (d / "abs").string();
         return CaseRun{{"contact", "--model", D(kDm), "--coordinates", D(kDmQ), "--prefix", target, "--out", (d / "c").string()},
                        {"myoknee contact: error: --prefix: '" + target + "' cannot be a file or folder name"}};
       }},
      {"muscles_prefix_dot_dot",
       [](const fs::path& d) {
         return CaseRun{{"muscles", "--model", D(kGc5), "--coordinates", D(kPsQ), "--prefix", "..", "--out", (d / "m").string()},
                        {"myoknee muscles: error: --prefix: '..' cannot be a file or folder name"}};
       }},
      {"passive_flexion_prefix_line_end",
       [](const fs::path& d) {
         return CaseRun{{"passive-flexion", "--model", D(kDm), "--prefix", "a\nb", "--out", (d / "pf").string()},
                        {"myoknee passive-flexion: error: --prefix: 'a\\x0ab' cannot be a file or folder name", "control character"}};
       }},
      {"contact_model_name_escapes",
       [](const fs::path& d) {
         const auto m = dmModelNamed(d, "../../x");
         fs::create_directories(d / "work" / "here");
         return CaseRun{{"contact", "--model", m, "--coordinates", D(kDmQ), "--out", (d / "work" / "here").string()},
                        {"myoknee contact: error: " + m + ": Model: model name (the default --prefix; pass --prefix to choose another) '../../x' cannot be"}};
       }},
      {"passive_flexion_model_name_escapes",
       [](const fs::path& d) {
         const auto m = dmModelNamed(d, "../../x");
         fs::create_directories(d / "work" / "here");
         return CaseRun{{"passive-flexion", "--model", m, "--out", (d / "work" / "here").string()},
                        {"myoknee passive-flexion: error: " + m + ": Model: model name", "'../../x' cannot be a file or folder name"}};
       }},
      {"muscles_model_name_escapes",
       [](const fs::path& d) {
         const auto m = put(d, "m.osim", replaceFirst(readText(D(kGc5)), "<Model name=\"Rajagopal_no_arms-scaled_x0.6_kneeFiso\">",
                                                      "<Model name=\"../../x\">"));
         fs::create_directories(d / "work" / "here");
         return CaseRun{{"muscles", "--model", m, "--coordinates", D(kPsQ), "--out", (d / "work" / "here").string()},
                        {"myoknee muscles: error: " + m + ": Model: model name", "'../../x' cannot be a file or folder name"}};
       }},
      {"muscles_coordinate_name_with_a_drive_colon",
       [](const fs::path& d) {
         // knee_angle_l renamed knee:angle_l everywhere (model and coordinates): its MomentArm file's name would hold ':'.
         const auto m = put(d, "m.osim", std::regex_replace(readText(D(kGc5)), std::regex("knee_angle_l"), "knee:angle_l"));
         const auto q = put(d, "q.mot", std::regex_replace(readText(D(kPsQ)), std::regex("knee_angle_l"), "knee:angle_l"));
         return CaseRun{{"muscles", "--model", m, "--coordinates", q, "--out", (d / "m").string()},
                        {"myoknee muscles: error: " + m + ": coordinate name (in the MomentArm file's name) 'knee:angle_l' cannot be a file or folder name",
                         "holds ':'"}};
       }},
      {"ik_setup_results_prefix_escapes",
       [](const fs::path& d) {
         std::string t = readText(D("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml"));
         const auto x = put(d, "setup.xml", replaceFirst(t, "<results_prefix>walking<", "<results_prefix>../../x<"));
         return CaseRun{{"ik", "--setup", x, "--model", D(kJamModel), "--markers", D(kJamTrc)},
                        {"myoknee ik: error: " + x + ": ", "results_prefix (line 9)", "'../../x' cannot be a file or folder name"}};
       }},
      // ---- header counts are hints, never allocation sizes (before: std::bad_alloc, exit 3)
      {"comak_coordinates_nrows_lies",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", std::regex_replace(readText(D(kDmQ)), std::regex("nRows=[0-9]+"), "nRows=99999999999"));
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", q, "--out", (d / "comak").string()},
                        {"myoknee comak: error: " + q + ": line ", "the header says nRows=99999999999 but the file has"}};
       }},
      {"id_coordinates_nrows_at_the_largest_count",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", std::regex_replace(readText(D(kPsQ)), std::regex("nRows=[0-9]+"), "nRows=9223372036854775807"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                        {"myoknee id: error: " + q + ": line ", "nRows=9223372036854775807 but the file has 132 data rows"}};
       }},
      {"ik_trc_num_frames_lies",
       [](const fs::path& d) {
         auto ls = lines(readText(D(kPsTrc)));
         ls[2] = setField(ls[2], 2, "99999999999");
         const auto t = put(d, "m.trc", join(ls, ls.size()));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", t, "--out", (d / "ik.mot").string()},
                        {"myoknee ik: error: " + t + ": line ", "the header says NumFrames=99999999999 but the file has 132 data rows"}};
       }},
      {"scale_marker_file_num_frames_lies",
       [](const fs::path& d) {
         auto ls = lines(readText(D("ps/models/Static_for_scaling.trc")));
         ls[2] = setField(ls[2], 2, "99999999999");
         const auto t = put(d, "static.trc", join(ls, ls.size()));
         return CaseRun{{"scale", "--setup", D("ps/models/SetupScaling.xml"), "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--markers", t,
                         "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + t + ": line ", "NumFrames=99999999999"}};
       }},
      // ---- plausibility of what parses (before: a SimTK exception, exit 3)
      {"scale_mass_1e300",
       [](const fs::path& d) {
         const auto x = put(d, "setup.xml", replaceFirst(readText(D("ps/models/SetupScaling.xml")), "<mass>75</mass>", "<mass>1e300</mass>"));
         return CaseRun{{"scale", "--setup", x, "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + x + ": ", "mass (line 5)", "mass 1e+300 kg: expected a subject's mass, at most 1000 kg"}};
       }},
      {"scale_setup_factor_1e300",
       [](const fs::path& d) {
         const auto x = put(d, "setup.xml", replaceFirst(readText(D("ps/models/SetupScaling.xml")), "<scales> 1.03 1.03 1.03</scales>",
                                                           "<scales> 1e300 1.03 1.03</scales>"));
         return CaseRun{{"scale", "--setup", x, "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + x + ": ", "scales (line 207)", "scale factor 1e+300: expected factors from 0.1 to 10"}};
       }},
      {"scale_marker_file_in_metres_declared_mm",
       [](const fs::path& d) {
         // The static trial's coordinates divided by 1000 (metres) under Units mm: every measured factor about 0.001.
         auto ls = lines(readText(D("ps/models/Static_for_scaling.trc")));
         for (size_t i = 5; i < ls.size(); ++i) {
           std::string row, cur;
           size_t field = 0;
           for (char c : ls[i] + "\t") {
             if (c != '\t') {
               cur += c;
               continue;
             }
             if (field >= 2 && !cur.empty()) cur = std::to_string(std::stod(cur) / 1000);
             row += (field ? "\t" : "") + cur;
             cur.clear();
             ++field;
           }
           ls[i] = row;
         }
         const auto t = put(d, "static.trc", join(ls, ls.size()));
         return CaseRun{{"scale", "--setup", D("ps/models/SetupScaling.xml"), "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--markers", t,
                         "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + t + ": ", "Measurement", "(experimental / model marker distance): expected 0.1 to 10; are the marker file's Units right?"}};
       }},
      // ---- steps, windows and frame counts bounded before anything is allocated
      {"passive_flexion_step_1e_minus_9",
       [](const fs::path& d) {
         return CaseRun{{"passive-flexion", "--model", D(kDm), "--step", "1e-9", "--out", (d / "pf").string()},
                        {"myoknee passive-flexion: error: --step 1e-09: 9e+10 frames from 0 to 90, more than the 2000000 a run takes",
                         "a step of at least 4.5e-05"}};
       }},
      {"passive_flexion_step_zero",
       [](const fs::path& d) {
         return CaseRun{{"passive-flexion", "--model", D(kDm), "--step", "0", "--out", (d / "pf").string()},
                        {"myoknee passive-flexion: error: --step 0: expected a finite step > 0"}};
       }},
      {"comak_step_1e_minus_9",
       [](const fs::path& d) {
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--step", "1e-9", "--out", (d / "comak").string()},
                        {"myoknee comak: error: --step 1e-09: ", "frames from 0 to ", "more than the 2000000 a run takes"}};
       }},
      {"comak_step_negative",
       [](const fs::path& d) {
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--step", "-0.01", "--out", (d / "comak").string()},
                        {"myoknee comak: error: --step: expected a number >= 0, got '-0.01'"}};
       }},
      {"comak_settings_time_step_1e_minus_9",
       [](const fs::path& d) {
         const auto x = put(d, "settings.xml", replaceFirst(readText(D(kDmComakSettings)), "<time_step>0.01</time_step>", "<time_step>1e-9</time_step>"));
         return CaseRun{{"comak", "--settings", x, "--model", D(kDm), "--coordinates", D(kDmQ), "--external-loads", D("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"), "--reserves", D(kDmReserves), "--out", (d / "comak").string()},
                        {"myoknee comak: error: time_step in " + x + " 1e-09: ", "more than the 2000000 a run takes"}};
       }},
      {"comak_window_before_the_data",
       [](const fs::path& d) {
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--start", "-9.9", "--end", "-9.88", "--out", (d / "comak").string()},
                        {"myoknee comak: error: " + D(kDmQ) + ": time range -9.9–-9.88 s holds no sample of the coordinates"}};
       }},
      {"comak_window_after_the_data_with_a_step",
       [](const fs::path& d) {
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--start", "50", "--end", "50.1", "--step", "0.01", "--out",
                         (d / "comak").string()},
                        {"myoknee comak: error: " + D(kDmQ) + ": times within the coordinates' 0–0.8 s; 50–", "s were asked"}};
       }},
      {"so_window_outside_the_data",
       [](const fs::path& d) {
         return CaseRun{{"so", "--model", D(kGc5), "--coordinates", D(kPsQ), "--start", "-9.9", "--end", "-9.88", "--out", (d / "so").string()},
                        {"myoknee so: error: ", "-9.9", "holds no sample of the coordinates"}};
       }},
      {"coordinates_resampled_at_a_picosecond_step",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoWithValue(kPsQ, "time", 1, "0.000000000001"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                        {"myoknee id: error: " + q + ": resampling at the smallest time step of the coordinates", "1e-12: ", "more than the 2000000 a run takes"}};
       }},
      // ---- filter cut-offs: finite, > 0, below the Nyquist frequency of the data (120 Hz here)
      {"so_lowpass_nan",
       [](const fs::path& d) {
         return CaseRun{{"so", "--model", D(kGc5), "--coordinates", D(kPsQ), "--lowpass", "nan", "--out", (d / "so").string()},
                        {"myoknee so: error: --lowpass: expected a cut-off in Hz > 0, or a negative number for no low-pass, got 'nan'"}};
       }},
      {"jcf_lowpass_inf",
       [](const fs::path& d) {
         return CaseRun{{"jcf", "--model", D(kGc5), "--coordinates", D(kPsQ), "--forces", D(kPsQ), "--lowpass", "inf", "--out", (d / "jcf").string()},
                        {"myoknee jcf: error: --lowpass: expected a cut-off in Hz > 0", "got 'inf'"}};
       }},
      {"id_lowpass_zero",
       [](const fs::path& d) {
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--lowpass", "0", "--out", (d / "id.sto").string()},
                        {"myoknee id: error: --lowpass: expected a cut-off in Hz > 0, or a negative number for no low-pass, got '0'"}};
       }},
      {"id_lowpass_at_nyquist",
       [](const fs::path& d) {
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--lowpass", "60", "--out", (d / "id.sto").string()},
                        {"myoknee id: error: " + D(kPsQ) + ": low-pass cut-off 60 Hz is at or above the Nyquist frequency 60 Hz",
                         "expected a cut-off below 60 Hz"}};
       }},
      {"muscles_lowpass_above_nyquist",
       [](const fs::path& d) {
         return CaseRun{{"muscles", "--model", D(kGc5), "--coordinates", D(kPsQ), "--lowpass", "1000", "--out", (d / "m").string()},
                        {"myoknee muscles: error: " + D(kPsQ) + ": low-pass cut-off 1000 Hz is at or above the Nyquist frequency"}};
       }},
      {"comak_settings_lowpass_above_nyquist",
       [](const fs::path& d) {
         const auto x = put(d, "settings.xml", replaceFirst(readText(D(kDmComakSettings)), "<lowpass_filter_frequency>6<",
                                                              "<lowpass_filter_frequency>500<"));
         return CaseRun{{"comak", "--settings", x, "--model", D(kDm), "--coordinates", D(kDmQ), "--external-loads", D("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"), "--reserves", D(kDmReserves), "--out", (d / "comak").string()},
                        {"myoknee comak: error: " + D(kDmQ) + ": low-pass cut-off 500 Hz is at or above the Nyquist frequency"}};
       }},
      {"study_variant_lowpass_zero",
       [](const fs::path& d) {
         std::string study = soStudy("dm", "bouncy1", "so");
         study = replaceFirst(study, "solver=\"static_optimization\"", "solver=\"static_optimization\" lowpass=\"0\"");
         return studyRun(d, study, {"Variant[@name='so'] (line 2)", "lowpass=\"0\": expected a cut-off > 0 Hz"});
       }},
      // ---- mesh units (before: a contact mesh in mm contacted nothing, 0 N without a word)
      {"contact_mesh_in_millimetres",
       [](const fs::path& d) {
         const auto m = dmModelWithMesh(d, "Tibial_Insert_Med.stl", "Tibial_Insert_Med.stl", stlScaled("dm-bouncy/model/Geometry/Tibial_Insert_Med.stl", 1000));
         return CaseRun{{"contact", "--model", m, "--coordinates", D(kDmQ), "--out", (d / "c").string()},
                        {"myoknee contact: error: " + m + ": ", "contact mesh 'tibia_cartilage_Med'", "m across, not a joint's (at most 1 m): is it in millimetres?"}};
       }},
      {"passive_flexion_mesh_in_millimetres",
       [](const fs::path& d) {
         const auto m = dmModelWithMesh(d, "Tibial_Insert_Lat.stl", "Tibial_Insert_Lat.stl", stlScaled("dm-bouncy/model/Geometry/Tibial_Insert_Lat.stl", 1000));
         return CaseRun{{"passive-flexion", "--model", m, "--out", (d / "pf").string()},
                        {"myoknee passive-flexion: error: " + m + ": ", "contact mesh 'tibia_cartilage_Lat'", "is it in millimetres?"}};
       }},
      // ---- time bases that do not overlap (before: CEINMS's execution ran with EMG 100 s off)
      {"emg_assisted_setup_emg_100_s_late",
       [](const fs::path& d) {
         const auto e = put(d, "emg.sto", ceinmsShifted(kCeinms + "data/_Running1_/emg.sto", 100));
         return CaseRun{{"emg-assisted", "--setup", ceinmsSetup(d, e, "")},
                        {"myoknee emg-assisted: error: " + e + ": the EMG covers 103.034 … ", "s and the lmt frames 3.164 … ",
                         "it starts after the first frame (are the files' time bases the same?)"}};
       }},
      {"emg_assisted_setup_emg_100_s_early",
       [](const fs::path& d) {
         const auto e = put(d, "emg.sto", ceinmsShifted(kCeinms + "data/_Running1_/emg.sto", -100));
         return CaseRun{{"emg-assisted", "--setup", ceinmsSetup(d, e, "")}, {"myoknee emg-assisted: error: " + e + ": the EMG ends before the lmt frame"}};
       }},
      {"emg_assisted_setup_torques_100_s_late",
       [](const fs::path& d) {
         const auto t = put(d, "torques.sto", ceinmsShifted(kCeinms + "data/_Running1_/externalTorques.sto", 100));
         return CaseRun{{"emg-assisted", "--setup", ceinmsSetup(d, "", t)},
                        {"myoknee emg-assisted: error: " + t + ": the external torques file covers 103.164", "it starts after the first frame"}};
       }},
      // ---- calibration: parameters in their physical ranges, bounded XML
      {"calibrate_subject_negative_tendon_slack_length",
       [](const fs::path& d) {
         const auto s = ceinmsSubjectWith(d, "<tendonSlackLength>0.02</tendonSlackLength>", "<tendonSlackLength>-0.02</tendonSlackLength>");
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + s + ": mtu addbrev_r: <tendonSlackLength>: -0.02: expected a length > 0 m"}};
       }},
      {"calibrate_subject_c1_outside_the_stable_filter",
       [](const fs::path& d) {
         const auto s = ceinmsSubjectWith(d, "<c1>0.768956</c1>", "<c1>1.2</c1>");
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + s + ": mtu addbrev_r: <c1>: 1.2: expected -1 < c1 < 1"}};
       }},
      {"calibrate_subject_pennation_90_degrees",
       [](const fs::path& d) {
         const auto s = ceinmsSubjectWith(d, "<pennationAngle unit=\"deg\">6</pennationAngle>", "<pennationAngle unit=\"deg\">90</pennationAngle>");
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + s + ": mtu addlong_r: <pennationAngle>: 90: expected an angle from 0 to below 90 degrees"}};
       }},
      {"calibrate_range_allows_a_negative_tendon_slack_length",
       [](const fs::path& d) {
         std::string c = readText(D(kCeinms + "calibration.xml"));
         const auto at = c.find("<name>tendonSlackLength</name>");
         EXPECT_NE(at, std::string::npos);
         const auto r0 = c.find("<range>", at), r1 = c.find("</range>", at);
         c.replace(r0, r1 + 8 - r0, "<range>-0.5 1.15</range>");
         const auto cal = put(d, "calibration.xml", c);
         std::string setup = calibrationSetup(D(kCeinms + "uncalibratedSubject.xml"), (d / "calibrated.xml").string());
         setup = replaceFirst(setup, D(kCeinms + "calibration.xml"), cal);
         const auto x = put(d, "setup.xml", setup);
         return CaseRun{{"calibrate", "--setup", x},
                        {"myoknee calibrate: error: " + cal + ": ", "<range>", "-0.5 … 1.15: expected a lower bound > 0 (the tendonSlackLength of a muscle is positive)"}};
       }},
      {"calibrate_subject_nested_10000_deep",
       [](const fs::path& d) {
         std::string open, close;
         for (int i = 0; i < 10000; ++i) open += "<x>", close += "</x>";
         const auto s = ceinmsSubjectWith(d, "</mtuDefault>", "</mtuDefault>" + open + close);
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + s + ": line 27: elements nested more than 100 deep"}};
       }},
      {"calibrate_max_evaluations_negative",
       [](const fs::path& d) {
         const auto x = put(d, "setup.xml", calibrationSetup(D(kCeinms + "uncalibratedSubject.xml"), (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x, "--max-evaluations", "-300"},
                        {"myoknee calibrate: error: --max-evaluations: expected a number > 0, got '-300'"}};
       }},
      {"inspect_osim_nested_500_deep",
       [](const fs::path& d) {
         std::string open, close;
         for (int i = 0; i < 500; ++i) open += "<x>", close += "</x>";
         const auto m = put(d, "m.osim", replaceFirst(readText(D(kGc5)), "</OpenSimDocument>", open + close + "</OpenSimDocument>"));
         return CaseRun{{"inspect", m}, {"myoknee inspect: error: " + m + ": line ", "elements nested more than 100 deep"}};
       }},
      {"id_external_loads_nested_500_deep",
       [](const fs::path& d) {
         std::string open, close;
         for (int i = 0; i < 500; ++i) open += "<x>", close += "</x>";
         const auto x = put(d, "loads.xml", replaceFirst(readText(D(kPsLoads)), "</OpenSimDocument>", open + close + "</OpenSimDocument>"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--external-loads", x, "--grf", D(kPsGrf), "--out", (d / "id.sto").string()},
                        {"myoknee id: error: " + x + ": line ", "elements nested more than 100 deep"}};
       }},
      // ---- outputs that cannot be written: exit 2 with the path and the reason (before: "internal error")
      {"study_out_under_a_file",
       [](const fs::path& d) {
         const auto f = put(d, "a-file", "x");
         const auto s = put(d, "study.xml", soStudy("dm", "bouncy1", "so"));
         return CaseRun{{"study", s, "--out", f + "/out"}, {"myoknee study: error: " + f + "/out: " + f + " is not a folder, so the output cannot be written there"}};
       }},
      {"comak_out_under_a_file",
       [](const fs::path& d) {
         const auto f = put(d, "a-file", "x");
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--out", f + "/out"}, {"myoknee comak: error: ", f, "is not a folder"}};
       }},
      {"run_out_under_a_file",
       [](const fs::path& d) {
         const auto f = put(d, "a-file", "x");
         return CaseRun{{"run", "--model", D(kDm), "--coordinates", D(kDmQ), "--body-weight", "686.5", "--knee-joint", "knee_r", "--out", f + "/out"},
                        {"myoknee run: error: ", f, "is not a folder"}};
       }},
      // ---- the unclear messages of issue 29, rewritten
      {"study_without_variants",
       [](const fs::path& d) {
         std::string study = soStudy("dm", "bouncy1", "so");
         study = replaceFirst(study, "  <Variant name=\"so\" solver=\"static_optimization\"/>\n", "");
         return studyRun(d, study, {"no <Variant>: a study runs every trial with every variant, so this one runs nothing"});
       }},
      {"study_folder_holding_a_run_without_resume",
       [](const fs::path& d) {
         const fs::path out = d / "work" / "here" / "out";
         fs::create_directories(out / "dm" / "bouncy1" / "so");
         writeText(out / "dm" / "bouncy1" / "so" / "run.txt", "status=ok\n");
         const auto s = put(d, "study.xml", soStudy("dm", "bouncy1", "so"));
         return CaseRun{{"study", s, "--out", out.string()},
                        {"myoknee study: error: " + out.string() + ": holds results of a study already (" + (out / "dm" / "bouncy1" / "so").string() +
                         "); pass --resume to continue that study, or choose another --out"}};
       }},
      {"study_folder_holding_scores_without_resume",
       [](const fs::path& d) {
         const fs::path out = d / "out";
         fs::create_directories(out);
         writeText(out / "scores.csv", "subject,trial,variant,quantity,item,window,metric,value\n");
         const auto s = put(d, "study.xml", soStudy("dm", "bouncy1", "so"));
         return CaseRun{{"study", s, "--out", out.string()},
                        {"myoknee study: error: " + out.string() + ": holds the results of a study already (its scores.csv); choose another --out"}};
       }},
      {"jcf_forces_beyond_any_muscle",
       [](const fs::path& d) {
         const auto f = put(d, "forces.sto", stoWithValue(kPsQ, "hip_flexion_r", 0, "1.7e308"));
         return CaseRun{{"jcf", "--model", D(kGc5), "--coordinates", D(kPsQ), "--forces", f, "--out", (d / "jcf").string()},
                        {"myoknee jcf: error: " + f + ": time 0 s, column 'hip_flexion_r': 1.7e+308: expected a muscle or actuator force"}};
       }},
      {"score_table_header_with_a_hidden_byte",
       [](const fs::path& d) {
         const auto t = put(d, "scores.csv", "subject,trial,variant,quantity,item,window,metric,\xC2\xA0value\np,t,v,moment,knee,whole,rmse,1\n");
         return CaseRun{{"stats", t, "--out", (d / "stats.csv").string()},
                        {"myoknee stats: error: " + t + ": line 1: expected the header 'subject,trial,variant,quantity,item,window,metric,value', found "
                         "'subject,trial,variant,quantity,item,window,metric,\\xc2\\xa0value'"}};
       }},
      {"emg_map_header_misspelt_after_a_byte_order_mark",
       [](const fs::path& d) {
         const auto m = put(d, "map.csv", "\xEF\xBB\xBF" "emg_chanel,muscle\nsemimem,semimem_r\n");
         return CaseRun{{"emg", "--emg", D(kDmEmg), "--map", m, "--envelope", "--out", (d / "e.sto").string()},
                        {"myoknee emg: error: " + m + ": line 1: expected the header 'emg_channel,muscle' or 'emg_channel,muscle,weight', found 'emg_chanel,muscle'"}};
       }},
      {"coordinates_file_empty",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", "");
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                        {"myoknee id: error: " + q + ": the file is empty (expected a .sto/.mot header ending with 'endheader')"}};
       }},
      // ---- .sto / .mot (io/table) through every subcommand that reads coordinates
      {"id_coordinates_zero_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kPsQ, 0));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + q + ": line ", "expected data rows after the label row"}};
       }},
      {"so_coordinates_zero_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kPsQ, 0));
         return CaseRun{{"so", "--model", D(kGc5), "--coordinates", q, "--out", (d / "so").string()},
                    {"myoknee so: error: " + q + ": line ", "expected data rows"}};
       }},
      {"emg_assisted_coordinates_zero_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kDmQ, 0));
         return CaseRun{{"emg-assisted", "--model", D(kDm), "--coordinates", q, "--emg", D(kDmEmg), "--map", D(kDmMap), "--out",
                     (d / "ea").string()},
                    {"myoknee emg-assisted: error: " + q + ": line ", "expected data rows"}};
       }},
      {"contact_coordinates_zero_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kDmQ, 0));
         return CaseRun{{"contact", "--model", D(kDm), "--coordinates", q, "--out", (d / "c").string()},
                    {"myoknee contact: error: " + q + ": line ", "expected data rows"}};
       }},
      {"emg_times_zero_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kDmQ, 0));
         return CaseRun{{"emg", "--emg", D(kDmEmg), "--map", D(kDmMap), "--envelope", "--times", q, "--out", (d / "e.sto").string()},
                    {"myoknee emg: error: " + q + ": line ", "expected data rows"}};
       }},
      {"emg_envelopes_zero_rows",
       [](const fs::path& d) {
         const auto e = put(d, "emg.sto", stoRows(kDmEmg, 0));
         return CaseRun{{"emg", "--emg", e, "--map", D(kDmMap), "--raw", "--out", (d / "e.sto").string()},
                    {"myoknee emg: error: " + e + ": line ", "expected data rows"}};
       }},
      {"jcf_forces_zero_rows",
       [](const fs::path& d) {
         const auto f = put(d, "forces.sto", stoRows(kPsQ, 0));
         return CaseRun{{"jcf", "--model", D(kGc5), "--coordinates", D(kPsQ), "--forces", f, "--body-weight-from-model", "--out",
                     (d / "jcf").string()},
                    {"myoknee jcf: error: " + f + ": line ", "expected data rows"}};
       }},
      {"id_coordinates_one_row",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kPsQ, 1));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + q + ": ", "1 data row;", "need at least 6"}};
       }},
      {"so_coordinates_two_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kPsQ, 2));
         return CaseRun{{"so", "--model", D(kGc5), "--coordinates", q, "--out", (d / "so").string()},
                    {"myoknee so: error: " + q + ": ", "2 data rows;", "need at least 6"}};
       }},
      {"muscles_coordinates_two_rows",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoRows(kPsQ, 2));
         return CaseRun{{"muscles", "--model", D(kGc5), "--coordinates", q, "--out", (d / "m").string()},
                    {"myoknee muscles: error: " + q + ": ", "2 data rows;"}};
       }},
      {"id_coordinates_not_a_number",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoWithValue(kPsQ, "hip_flexion_r", 3, "12,5"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + q + ": line ", "hip_flexion_r", "expected a number, found '12,5'"}};
       }},
      {"id_coordinates_time_not_increasing",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoWithValue(kPsQ, "time", 5, "0"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + q + ": line ", "does not increase"}};
       }},
      {"id_coordinates_truncated_row",
       [](const fs::path& d) {
         std::string t = readText(D(kPsQ));
         t = t.substr(0, t.size() - 40);
         const auto q = put(d, "q.mot", t);
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + q + ": line ", "truncated row?"}};
       }},
      // ---- plausibility of coordinates (mechanics/kinematics)
      {"id_degrees_declared_radians",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", replaceFirst(readText(D(kPsQ)), "inDegrees=yes", "inDegrees=no"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", q, "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + q + ": column '", "not a plausible angle", "inDegrees=no"}};
       }},
      {"so_coordinate_1e30",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoWithValue(kPsQ, "hip_flexion_r", 4, "1e30"));
         return CaseRun{{"so", "--model", D(kGc5), "--coordinates", q, "--out", (d / "so").string()},
                    {"myoknee so: error: " + q + ": column 'hip_flexion_r', time ", "not a plausible angle"}};
       }},
      {"contact_knee_translation_1e20",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoWithValue(kDmQ, "knee_tx_r", 2, "1e20"));
         return CaseRun{{"contact", "--model", D(kDm), "--coordinates", q, "--out", (d / "c").string()},
                    {"myoknee contact: error: " + q + ": column 'knee_tx_r', time ", "not a plausible translation"}};
       }},
      {"contact_knee_translation_1km",
       [](const fs::path& d) {
         const auto q = put(d, "q.mot", stoWithValue(kDmQ, "knee_ty_r", 0, "1000"));
         return CaseRun{{"contact", "--model", D(kDm), "--coordinates", q, "--out", (d / "c").string()},
                    {"myoknee contact: error: " + q + ": column 'knee_ty_r'", "1000 m is not a plausible translation"}};
       }},
      // ---- .osim (io/osim) and the reserves ForceSet
      {"inspect_osim_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D(kGc5));
         const auto m = put(d, "m.osim", t.substr(0, t.size() / 3));
         return CaseRun{{"inspect", m}, {"myoknee inspect: error: " + m + ": line ", "not well-formed XML"}};
       }},
      {"inspect_osim_nan_mass",
       [](const fs::path& d) {
         const auto m = put(d, "m.osim", replaceFirst(readText(D(kGc5)), "<mass>11.7243187278495</mass>", "<mass>nan</mass>"));
         return CaseRun{{"inspect", m}, {"myoknee inspect: error: " + m + ": ", "(line 45)", "mass must be a finite number"}};
       }},
      {"id_osim_inf_mass",
       [](const fs::path& d) {
         const auto m = put(d, "m.osim", replaceFirst(readText(D(kGc5)), "<mass>11.7243187278495</mass>", "<mass>inf</mass>"));
         return CaseRun{{"id", "--model", m, "--coordinates", D(kPsQ), "--out", (d / "id.sto").string()},
                    {"myoknee id: error: " + m + ": ", "(line 45)", "mass must be a finite number"}};
       }},
      {"inspect_reserve_on_unknown_coordinate",
       [](const fs::path& d) {
         const auto r = put(d, "r.xml", replaceFirst(readText(D(kDmReserves)), "<coordinate>pelvis_tilt</coordinate>",
                                                     "<coordinate>no_such_coordinate</coordinate>"));
         return CaseRun{{"inspect", D(kDm), "--reserves", r}, {"myoknee inspect: error: " + r, "no_such_coordinate"}};
       }},
      {"so_reserve_on_unknown_coordinate",
       [](const fs::path& d) {
         const auto r = put(d, "r.xml", replaceFirst(readText(D(kDmReserves)), "<coordinate>pelvis_tilt</coordinate>",
                                                     "<coordinate>no_such_coordinate</coordinate>"));
         return CaseRun{{"so", "--model", D(kDm), "--coordinates", D(kDmQ), "--reserves", r, "--out", (d / "so").string()},
                    {"myoknee so: error: " + r, "no_such_coordinate"}};
       }},
      // ---- meshes (io/mesh) through the contact meshes of a model
      {"inspect_stl_cut_after_a_facet",
       [](const fs::path& d) {
         const auto m = dmModelWithMesh(d, "Tibial_Insert_Med.stl", "Tibial_Insert_Med.stl",
                                        stlCutAfterFacet("dm-bouncy/model/Geometry/Tibial_Insert_Med.stl"));
         return CaseRun{{"inspect", m}, {"Tibial_Insert_Med.stl: line ", "file ends without endsolid"}};
       }},
      {"contact_stl_nan_vertex",
       [](const fs::path& d) {
         std::string t = readText(D("dm-bouncy/model/Geometry/Tibial_Insert_Lat.stl"));
         const auto at = t.find("vertex", t.size() / 2);
         t.replace(at, t.find('\n', at) - at, "vertex nan 0 0");
         const auto m = dmModelWithMesh(d, "Tibial_Insert_Lat.stl", "Tibial_Insert_Lat.stl", t);
         return CaseRun{{"contact", "--model", m, "--coordinates", D(kDmQ), "--out", (d / "c").string()},
                    {"myoknee contact: error: ", "Tibial_Insert_Lat.stl: line ", "three finite numbers"}};
       }},
      {"inspect_stl_binary_truncated",
       [](const fs::path& d) {
         std::string bin(84 + 50 * 10, '\0');
         const uint32_t n = 10;
         std::memcpy(&bin[80], &n, 4);
         const auto m = dmModelWithMesh(d, "Femoral_Component.stl", "Femoral_Component.stl", bin.substr(0, bin.size() - 7));
         return CaseRun{{"inspect", m}, {"Femoral_Component.stl: ", "truncated or corrupt binary STL"}};
       }},
      {"inspect_vtp_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D("dm-bouncy/model/Geometry/femur_l.vtp"));
         const auto m = dmModelWithMesh(d, "Femoral_Component.stl", "femoral.vtp", t.substr(0, t.size() / 2));
         return CaseRun{{"inspect", m}, {"femoral.vtp: line ", "not well-formed XML"}};
       }},
      {"inspect_obj_bad_index",
       [](const fs::path& d) {
         const auto m = dmModelWithMesh(d, "Femoral_Component.stl", "femoral.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
         return CaseRun{{"inspect", m}, {"femoral.obj: line 4"}};
       }},
      // ---- ExternalLoads (io/external_loads)
      {"id_external_loads_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D(kPsLoads));
         const auto x = put(d, "loads.xml", t.substr(0, t.size() / 2));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--external-loads", x, "--grf", D(kPsGrf), "--out",
                     (d / "id.sto").string()},
                    {"myoknee id: error: " + x + ": line ", "not well-formed XML"}};
       }},
      {"id_external_loads_unknown_body",
       [](const fs::path& d) {
         const auto x = put(d, "loads.xml", replaceFirst(readText(D(kPsLoads)), "<applied_to_body>calcn_l", "<applied_to_body>no_body"));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--external-loads", x, "--grf", D(kPsGrf), "--out",
                     (d / "id.sto").string()},
                    {"myoknee id: error: ", "no_body"}};
       }},
      {"id_grf_data_truncated",
       [](const fs::path& d) {
         std::string t = readText(D(kPsGrf));
         const auto g = put(d, "grf.mot", t.substr(0, t.size() - 30));
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--external-loads", D(kPsLoads), "--grf", g, "--out",
                     (d / "id.sto").string()},
                    {"myoknee id: error: " + g + ": line ", "truncated row?"}};
       }},
      // ---- .trc (io/trc) and IK settings / task sets (io/ik_settings) through ik
      {"ik_trc_zero_frames",
       [](const fs::path& d) {
         auto ls = lines(readText(D(kPsTrc)));
         ls[2] = setField(ls[2], 2, "0");
         const auto t = put(d, "m.trc", join(ls, 5));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", t, "--out", (d / "ik.mot").string()},
                    {"myoknee ik: error: " + t + ": line ", "expected marker frames after the header"}};
       }},
      {"ik_trc_mm_declared_m",
       [](const fs::path& d) {
         auto ls = lines(readText(D(kPsTrc)));
         ls[2] = std::regex_replace(ls[2], std::regex("\tmm\t"), "\tm\t");
         const auto t = put(d, "m.trc", join(ls, ls.size()));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", t, "--out", (d / "ik.mot").string()},
                    {"myoknee ik: error: " + t + ": line 3", "(Units m)", "mm written as m"}};
       }},
      {"ik_trc_unknown_units",
       [](const fs::path& d) {
         auto ls = lines(readText(D(kPsTrc)));
         ls[2] = std::regex_replace(ls[2], std::regex("\tmm\t"), "\tinch\t");
         const auto t = put(d, "m.trc", join(ls, ls.size()));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", t, "--out", (d / "ik.mot").string()},
                    {"myoknee ik: error: " + t + ": line 3", "unknown Units 'inch'"}};
       }},
      {"ik_trc_too_few_markers",
       [](const fs::path& d) {
         const auto t = put(d, "m.trc", trcFirstMarkers(kPsTrc, 4));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", t, "--out", (d / "ik.mot").string()},
                    {"myoknee ik: error: " + t + ": ", "too few markers to determine the coordinates"}};
       }},
      {"ik_start_after_end",
       [](const fs::path& d) {
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", D(kPsTrc), "--start", "0.5", "--end", "0.1", "--out",
                     (d / "ik.mot").string()},
                    {"myoknee ik: error: --start 0.5 s is after --end 0.1 s"}};
       }},
      {"ik_task_unknown_coordinate",
       [](const fs::path& d) {
         const auto x = put(d, "tasks.xml", taskSet(kPsTrc, "<IKCoordinateTask name=\"no_such_coordinate\"><apply>true</apply>"
                                                            "<weight>1</weight></IKCoordinateTask>\n"));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", D(kPsTrc), "--tasks", x, "--out", (d / "ik.mot").string()},
                    {"myoknee ik: error: " + x + ": ", "(line ", "coordinate 'no_such_coordinate' does not exist"}};
       }},
      {"ik_setup_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml"));
         const auto x = put(d, "setup.xml", t.substr(0, t.size() / 2));
         return CaseRun{{"ik", "--model", D(kGc5), "--markers", D(kPsTrc), "--setup", x, "--out", (d / "ik.mot").string()},
                    {"myoknee ik: error: " + x + ": line ", "not well-formed XML"}};
       }},
      // ---- C3D (io/c3d) through c3d-export and emg --c3d
      {"c3d_export_truncated",
       [](const fs::path& d) {
         const auto c = put(d, "t.c3d", readText(D(kPsC3d)).substr(0, 300));
         return CaseRun{{"c3d-export", c, "--out", (d / "out").string()}, {"myoknee c3d-export: error: " + c + ": byte "}};
       }},
      {"c3d_export_garbage_parameters",
       [](const fs::path& d) {
         std::string t = readText(D(kPsC3d));
         const size_t start = 512 * (static_cast<unsigned char>(t[0]) - 1);
         for (size_t i = start + 4; i < start + 200; ++i) t[i] = static_cast<char>(0x80 + (i * 37) % 120);
         const auto c = put(d, "g.c3d", t);
         return CaseRun{{"c3d-export", c, "--out", (d / "out").string()}, {"myoknee c3d-export: error: " + c + ": byte "}};
       }},
      {"emg_c3d_not_a_c3d",
       [](const fs::path& d) {
         const auto c = put(d, "n.c3d", readText(D(kPsQ)));
         return CaseRun{{"emg", "--c3d", c, "--raw", "--map", D(kDmMap), "--out", (d / "e.sto").string()},
                    {"myoknee emg: error: " + c + ": byte 1", "not a C3D file"}};
       }},
      // ---- EMG map (io/emg_map) and EMG signals
      {"emg_assisted_map_unknown_muscle",
       [](const fs::path& d) {
         const auto m = put(d, "map.csv", "emg_channel,muscle\nsemimem,no_such_muscle\n");
         return CaseRun{{"emg-assisted", "--model", D(kDm), "--coordinates", D(kDmQ), "--emg", D(kDmEmg), "--map", m, "--out",
                     (d / "ea").string()},
                    {"myoknee emg-assisted: error: " + m + ": line 2", "no_such_muscle"}};
       }},
      {"emg_map_without_comma",
       [](const fs::path& d) {
         const auto m = put(d, "map.csv", "emg_channel,muscle\nsemimem semimem_r\n");
         return CaseRun{{"emg", "--emg", D(kDmEmg), "--map", m, "--envelope", "--out", (d / "e.sto").string()},
                    {"myoknee emg: error: " + m + ": line 2"}};
       }},
      {"emg_raw_below_band_pass_nyquist",
       [](const fs::path& d) {
         return CaseRun{{"emg", "--emg", D(kDmEmg), "--map", D(kDmMap), "--raw", "--out", (d / "e.sto").string()},
                    {"myoknee emg: error: " + D(kDmEmg) + ": raw EMG sampled at 120 Hz", "half the sampling rate"}};
       }},
      // ---- command-line errors (CLI11) go through exit 2 and "myoknee <sub>: error:"
      {"id_missing_model_file",
       [](const fs::path& d) {
         return CaseRun{{"id", "--model", (d / "none.osim").string(), "--coordinates", D(kPsQ), "--out", (d / "id.sto").string()},
                    {"myoknee id: error: --model: File does not exist: " + (d / "none.osim").string()}};
       }},
      {"so_unknown_option",
       [](const fs::path& d) {
         return CaseRun{{"so", "--model", D(kGc5), "--coordinates", D(kPsQ), "--frobnicate", "--out", (d / "so").string()},
                    {"myoknee so: error: ", "--frobnicate"}};
       }},
      {"unknown_subcommand",
       [](const fs::path&) { return CaseRun{{"frobnicate"}, {"myoknee: error: "}}; }},
      {"passive_flexion_max_iterations_negative",
       [](const fs::path& d) {
         return CaseRun{{"passive-flexion", "--model", D(kDm), "--max-iterations", "-1", "--out", (d / "pf").string()},
                    {"myoknee passive-flexion: error: --max-iterations: expected a number > 0, got '-1'"}};
       }},
      // ---- flags that were ignored or unchecked
      {"id_grf_without_external_loads",
       [](const fs::path& d) {
         return CaseRun{{"id", "--model", D(kGc5), "--coordinates", D(kPsQ), "--grf", D(kPsGrf), "--out", (d / "id.sto").string()},
                    {"myoknee id: error: --grf " + D(kPsGrf), "--external-loads, which was not given"}};
       }},
      {"emg_assisted_alpha_negative",
       [](const fs::path& d) {
         return CaseRun{{"emg-assisted", "--model", D(kDm), "--coordinates", D(kDmQ), "--emg", D(kDmEmg), "--map", D(kDmMap), "--alpha",
                     "-1", "--out", (d / "ea").string()},
                    {"myoknee emg-assisted: error: --alpha: expected a number >= 0, got '-1'"}};
       }},
      {"emg_assisted_delay_negative",
       [](const fs::path& d) {
         return CaseRun{{"emg-assisted", "--model", D(kDm), "--coordinates", D(kDmQ), "--emg", D(kDmEmg), "--map", D(kDmMap), "--delay",
                     "-1", "--out", (d / "ea").string()},
                    {"myoknee emg-assisted: error: --delay: expected a number >= 0, got '-1'"}};
       }},
      {"comak_delay_negative",
       [](const fs::path& d) {
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--emg", D(kDmEmg), "--map", D(kDmMap), "--delay",
                     "-1", "--out", (d / "comak").string()},
                    {"myoknee comak: error: --delay: expected a number >= 0, got '-1'"}};
       }},
      {"comak_joint_mechanics_settings_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D("dm-bouncy/reference-comak/inputs/joint_mechanics_settings.xml"));
         const auto x = put(d, "jm.xml", t.substr(0, t.size() / 2));
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--joint-mechanics-settings", x, "--out", (d / "comak").string()},
                    {"myoknee comak: error: " + x + ": line ", "not well-formed XML"}};
       }},
      {"comak_joint_mechanics_settings_output_list",
       [](const fs::path& d) {
         std::string t = readText(D("dm-bouncy/reference-comak/inputs/joint_mechanics_settings.xml"));
         t.replace(t.find("<contact_outputs>all<"), 21, "<contact_outputs>total_contact_force<");
         const auto x = put(d, "jm.xml", t);
         return CaseRun{{"comak", "--model", D(kDm), "--coordinates", D(kDmQ), "--joint-mechanics-settings", x, "--out", (d / "comak").string()},
                    {"myoknee comak: error: " + x + ": ", "contact_outputs (line ", "'all' or 'none'"}};
       }},
      {"emg_assisted_gamma_in_hybrid_mode",
       [](const fs::path& d) {
         return CaseRun{{"emg-assisted", "--model", D(kDm), "--coordinates", D(kDmQ), "--emg", D(kDmEmg), "--map", D(kDmMap), "--mode",
                     "hybrid", "--gamma", "3", "--out", (d / "ea").string()},
                    {"myoknee emg-assisted: error: --gamma", "hybrid mode"}};
       }},
      // ---- FunctionSet (io/function_set) through ik --secondary-functions
      {"ik_secondary_functions_x_y_mismatch",
       [](const fs::path& d) {
         // The knee_tx_r spline (line 13) loses the last of its 20 y values.
         const std::string t = readText(D(kJamFunctions));
         const auto tx = t.find("<SimmSpline name=\"/jointset/knee_r/knee_tx_r\">");
         const auto yEnd = t.find("</y>", tx);
         const auto lastY = t.rfind(' ', yEnd);
         const auto f = put(d, "functions.xml", t.substr(0, lastY) + t.substr(yEnd));
         return CaseRun{{"ik", "--model", D(kJamModel), "--markers", D(kJamTrc), "--secondary-functions", f,
                         "--secondary-coupled-coordinate", "knee_flex_r", "--out", (d / "ik.mot").string()},
                        {"myoknee ik: error: " + f + ": ", "SimmSpline[@name='/jointset/knee_r/knee_tx_r'] (line 13)", "x has 20 values but y has 19"}};
       }},
      {"ik_secondary_functions_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D(kJamFunctions));
         const auto f = put(d, "functions.xml", t.substr(0, t.size() / 2));
         return CaseRun{{"ik", "--model", D(kJamModel), "--markers", D(kJamTrc), "--secondary-functions", f,
                         "--secondary-coupled-coordinate", "knee_flex_r", "--out", (d / "ik.mot").string()},
                        {"myoknee ik: error: " + f + ": line ", "not well-formed XML"}};
       }},
      // ---- CEINMS subject and calibration setup (io/ceinms, io/ceinms_calibration) through calibrate
      {"calibrate_subject_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D(kCeinms + "uncalibratedSubject.xml"));
         const auto s = put(d, "subject.xml", t.substr(0, t.size() / 2));
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + s + ": line ", "not well-formed XML"}};
       }},
      {"calibrate_subject_missing",
       [](const fs::path& d) {
         const std::string s = (d / "no-such-subject.xml").string();
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x},
                        {"myoknee calibrate: error: " + s + ": file not found (subjectFile in " + x + ")"}};
       }},
      {"calibrate_subject_bad_number",
       [](const fs::path& d) {
         const std::string t = readText(D(kCeinms + "uncalibratedSubject.xml"));
         const auto s = put(d, "subject.xml", replaceFirst(t, "<damping>0.1</damping>", "<damping>0,1</damping>"));
         const auto x = put(d, "setup.xml", calibrationSetup(s, (d / "calibrated.xml").string()));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + s + ": <damping>", "expected a finite number, found '0,1'"}};
       }},
      {"calibrate_setup_truncated",
       [](const fs::path& d) {
         const std::string t = calibrationSetup(D(kCeinms + "uncalibratedSubject.xml"), (d / "calibrated.xml").string());
         const auto x = put(d, "setup.xml", t.substr(0, t.find("<calibrationFile>")));
         return CaseRun{{"calibrate", "--setup", x}, {"myoknee calibrate: error: " + x + ": line 5", "not well-formed XML"}};
       }},
      // ---- COMAK settings (io/comak_settings) through comak --settings
      {"comak_settings_unknown_element",
       [](const fs::path& d) {
         const auto x = put(d, "settings.xml", replaceFirst(readText(D(kDmComakSettings)), "<COMAKTool>\n",
                                                              "<COMAKTool>\n<frobnicate>1</frobnicate>\n"));
         return CaseRun{{"comak", "--settings", x, "--model", D(kDm), "--coordinates", D(kDmQ), "--out", (d / "comak").string()},
                        {"myoknee comak: error: " + x + ": ", "/COMAKTool/frobnicate (line 4)", "unknown element of COMAKTool"}};
       }},
      {"comak_settings_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D(kDmComakSettings));
         const auto x = put(d, "settings.xml", t.substr(0, t.size() / 2));
         return CaseRun{{"comak", "--settings", x, "--model", D(kDm), "--coordinates", D(kDmQ), "--out", (d / "comak").string()},
                        {"myoknee comak: error: " + x + ": line ", "not well-formed XML"}};
       }},
      // ---- COMAK settings of a study's variant (io/study_file: comak_settings), stopped before any run
      {"study_comak_settings_missing",
       [](const fs::path& d) {
         const std::string x = (d / "no-such-settings.xml").string();
         const auto s = put(d, "study.xml", comakSettingsStudy(x));
         return CaseRun{{"study", s, "--out", (d / "study").string()},
                        {"myoknee study: error: " + s + ": ", "Variant[@name='comak_jam'] (line 2)", "comak_settings=\"" + x + "\": file " + x + " does not exist"}};
       }},
      {"study_comak_settings_unknown_element",
       [](const fs::path& d) {
         const auto x = put(d, "settings.xml", replaceFirst(readText(D(kDmComakSettings)), "<COMAKTool>\n",
                                                              "<COMAKTool>\n<frobnicate>1</frobnicate>\n"));
         const auto s = put(d, "study.xml", comakSettingsStudy(x));
         return CaseRun{{"study", s, "--out", (d / "study").string()},
                        {"myoknee study: error: " + s + ": ", "(line 2)", "comak_settings=\"" + x + "\": " + x + ": ",
                         "/COMAKTool/frobnicate (line 4)", "unknown element of COMAKTool"}};
       }},
      // ---- ScaleTool setups (io/scale_settings) through scale --setup
      {"scale_setup_truncated",
       [](const fs::path& d) {
         const std::string t = readText(D("ps/models/SetupScaling.xml"));
         const auto x = put(d, "setup.xml", t.substr(0, t.size() / 2));
         return CaseRun{{"scale", "--setup", x, "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + x + ": line ", "not well-formed XML"}};
       }},
      {"scale_setup_unknown_element",
       [](const fs::path& d) {
         const auto x = put(d, "setup.xml", replaceFirst(readText(D("ps/models/SetupScaling.xml")), "<ModelScaler>\n",
                                                           "<ModelScaler>\n<frobnicate>1</frobnicate>\n"));
         return CaseRun{{"scale", "--setup", x, "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + x + ": ", "ModelScaler/frobnicate (line 21)", "found <frobnicate>"}};
       }},
      {"scale_setup_coordinate_file",
       [](const fs::path& d) {
         const auto x = put(d, "setup.xml", replaceFirst(readText(D("ps/models/SetupScaling.xml")), "<coordinate_file>Unassigned</coordinate_file>",
                                                           "<coordinate_file>static.mot</coordinate_file>"));
         return CaseRun{{"scale", "--setup", x, "--model", D("ps/models/Rajagopal2015_no_arms.osim"), "--out", (d / "scaled.osim").string()},
                        {"myoknee scale: error: " + x + ": ", "MarkerPlacer/coordinate_file (line ", "does not read one yet"}};
       }},
      // ---- outputs
      {"demo_out_under_a_file",
       [](const fs::path& d) {
         const auto f = put(d, "a-file", "x");
         return CaseRun{{"demo", "--out", f + "/demo"}, {"myoknee demo: error: " + f + "/demo: ", "is not a folder"}};
       }},
      {"score_missing_column",
       [](const fs::path& d) {
         return CaseRun{{"score", "--estimate", D(kPsQ), "--reference", D(kPsQ), "--columns", "no_such_column", "--out",
                     (d / "s.csv").string()},
                    {"myoknee score: error: " + D(kPsQ) + ": missing column 'no_such_column'"}};
       }},
  };
  return all;
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

class BadInput : public ::testing::TestWithParam<size_t> {};

TEST_P(BadInput, ExitsWithTheMessageAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const Case& c = cases()[GetParam()];
  const fs::path dir = tempDir(std::string("bad_input_") + c.name);
  const CaseRun run = c.make(dir);
  const std::set<std::string> before = listing(dir);
  const auto r = runCliVector(dir, run.args);
  EXPECT_EQ(r.exitCode, run.exitCode) << r.output;
  for (const auto& piece : run.pieces) EXPECT_NE(r.output.find(piece), std::string::npos) << "'" << piece << "' not in:\n" << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  // Never a temporary of the tool's own (issue 29 item 6), unless the user typed such a name.
  const auto mentions = [](const std::vector<std::string>& v) {
    return std::any_of(v.begin(), v.end(), [](const std::string& a) { return a.find("tmp-") != std::string::npos; });
  };
  const bool typed = mentions(run.args) || mentions(run.pieces);
  if (!typed) EXPECT_EQ(r.output.find(".myoknee-tmp-"), std::string::npos) << r.output;
  if (!typed) EXPECT_EQ(r.output.find(".tmp-"), std::string::npos) << r.output;
  for (char ch : r.output) ASSERT_TRUE(ch == '\n' || ch == '\t' || static_cast<unsigned char>(ch) >= 0x20) << "control byte in:\n" << r.output;
  EXPECT_EQ(listing(dir), before) << "the run left files behind";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, ::testing::Range<size_t>(0, cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) { return std::string(cases()[info.param].name); });

TEST(BadInputCatalogue, HasAtLeastOneHundredTwentyNineCases) { EXPECT_GE(cases().size(), 129u); }  // 69 before issue 29, and 60 more

}  // namespace

namespace {

// A frame with every marker missing is a warning, not a marker error of 0: its marker errors are
// written 0 with markers_present 0 (Storage reads no NaN), it counts as not converged (exit 1), and
// the log names its time.
TEST(BadInputIk, AFrameWithoutMarkersIsNamedAndFlaggedWithoutMarkers) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("bad_input_ik_frame_without_markers");
  auto ls = lines(readText(D(kPsTrc)));
  // The second frame (line 8): frame number and time kept, every coordinate field emptied.
  const size_t fields = static_cast<size_t>(std::count(ls[7].begin(), ls[7].end(), '\t')) + 1;
  const size_t second = ls[7].find('\t', ls[7].find('\t') + 1);
  const std::string row = ls[7].substr(0, second) + std::string(fields - 2, '\t');
  ls[7] = row;
  const auto t = put(dir, "gap.trc", join(ls, ls.size()));
  const auto r = runCliVector(dir, {"ik", "--model", D(kGc5), "--markers", t, "--start", "0", "--end", "0.06", "--out",
                                    (dir / "ik.mot").string()});
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("t = 0.0080 s: no tracked marker present in " + t), std::string::npos) << r.output;
  const std::string errors = readText(dir / "ik_ik_marker_errors.sto");
  EXPECT_NE(errors.find("\n0.008\t0\t0\t0\t0\n"), std::string::npos) << errors;
  EXPECT_EQ(errors.find("NaN", errors.find("endheader")), std::string::npos) << errors;
  EXPECT_NE(errors.find("\n0.017\t"), std::string::npos) << errors;
}

}  // namespace
