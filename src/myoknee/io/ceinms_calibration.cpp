#include "myoknee/io/ceinms_calibration.h"

#include <fmt/format.h>
#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/text_scan.h"

namespace myoknee::io {
namespace {

struct Doc {
  std::string file;
  std::filesystem::path folder;
  pugi::xml_document doc;
  explicit Doc(const std::string& path) : file(path), folder(std::filesystem::path(path).parent_path()) {
    // Read whole first, so that a parse error is reported by line (as the other readers do).
    const std::string bytes = text::readFile(path);
    detail::parseXml(path, bytes, doc);
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(inputMessage(file, where, what));
  }
  pugi::xml_node root(const char* name) const {
    const pugi::xml_node r = doc.child(name);
    if (!r) fail("", std::string("expected a <") + name + "> root element");
    return r;
  }
  std::string text(pugi::xml_node parent, const char* name, bool required = true) const {
    const std::string s(text::trim(parent.child_value(name)));
    if (s.empty() && required) fail(std::string("<") + parent.name() + ">", std::string("missing <") + name + ">");
    return s;
  }
  std::string path(pugi::xml_node parent, const char* name) const {
    const std::filesystem::path p(text(parent, name));
    return (p.is_absolute() ? p : folder / p).lexically_normal().string();
  }
  std::string resolve(const std::string& s) const {
    const std::filesystem::path p(s);
    return (p.is_absolute() ? p : folder / p).lexically_normal().string();
  }
  /// A count: a whole number from 0 to 1e15 (a cast of 1e300 is undefined behaviour).
  long count(pugi::xml_node parent, const char* name, long fallback) const {
    const double v = number(parent, name, static_cast<double>(fallback));
    if (!(v >= 0 && v <= 1e15 && std::floor(v) == v))
      fail(std::string("<") + name + ">", "expected a whole number from 0 to 1e15, found " + text::inQuotes(text::trim(parent.child_value(name))));
    return static_cast<long>(v);
  }
  double number(pugi::xml_node parent, const char* name, double fallback) const {
    const pugi::xml_node n = parent.child(name);
    if (!n) return fallback;
    double v = 0;
    const std::string_view s = text::trim(n.child_value());
    if (text::parseDouble(s, v) != text::NumberStatus::ok || !std::isfinite(v))
      fail(std::string("<") + name + ">", "expected a finite number, found " + text::inQuotes(s));
    return v;
  }
};

std::vector<std::string> words(const char* s) {
  std::vector<std::string> w;
  std::istringstream in(s);
  for (std::string t; in >> t;) w.push_back(t);
  return w;
}

/// <simulatedAnnealing> into any settings struct with CEINMS's field names (defaults where absent).
template <class S>
void readAnnealing(const Doc& d, pugi::xml_node sa, S& s) {
  s.noEpsilon = static_cast<int>(std::min(d.count(sa, "noEpsilon", s.noEpsilon), 1000000000L));
  s.rt = d.number(sa, "rt", s.rt);
  s.T = d.number(sa, "T", s.T);
  s.NS = static_cast<int>(std::min(d.count(sa, "NS", s.NS), 1000000000L));
  s.NT = static_cast<int>(std::min(d.count(sa, "NT", s.NT), 1000000000L));
  s.epsilon = d.number(sa, "epsilon", s.epsilon);
  s.maxNoEval = d.count(sa, "maxNoEval", s.maxNoEval);
  if (s.NS < 1 || s.NT < 1 || s.noEpsilon < 1 || !(s.rt > 0 && s.rt < 1) || !(s.T > 0) || s.maxNoEval < 1)
    d.fail("<simulatedAnnealing>", "expected NS, NT, noEpsilon, maxNoEval >= 1, 0 < rt < 1 and T > 0");
}

}  // namespace

CeinmsCalibrationSetup readCeinmsCalibrationSetup(const std::string& path) {
  Doc d(path);
  const pugi::xml_node r = d.root("ceinmsCalibration");
  CeinmsCalibrationSetup s;
  s.subjectFile = d.path(r, "subjectFile");
  s.excitationGeneratorFile = d.path(r, "excitationGeneratorFile");
  s.calibrationFile = d.path(r, "calibrationFile");
  s.outputSubjectFile = d.path(r, "outputSubjectFile");
  return s;
}

CeinmsCalibrationSettings readCeinmsCalibrationSettings(const std::string& path) {
  Doc d(path);
  const pugi::xml_node r = d.root("calibration");
  CeinmsCalibrationSettings s;
  const pugi::xml_node sa = r.child("algorithm").child("simulatedAnnealing");
  if (!sa) d.fail("<calibration>", "missing <algorithm><simulatedAnnealing> (the only algorithm supported)");
  readAnnealing(d, sa, s);
  if (const pugi::xml_node m = r.child("NMSmodel")) {
    if (m.child("type") && !m.child("type").child("openLoop"))
      d.fail("<NMSmodel><type>", "only <openLoop/> calibration is supported (CEINMS calibrates open-loop)");
    if (const pugi::xml_node t = m.child("tendon")) {
      if (!t.child("stiff")) d.fail("<NMSmodel><tendon>", "only the <stiff/> tendon is supported for calibration yet");
    }
    if (const pugi::xml_node a = m.child("activation"))
      if (!a.child("exponential")) d.fail("<NMSmodel><activation>", "only <exponential/> activation is supported for calibration yet");
  }
  static const std::set<std::string> known = {"c1", "c2", "shapeFactor", "optimalFibreLength", "tendonSlackLength",
                                              "strengthCoefficient"};
  for (pugi::xml_node st : r.child("calibrationSteps").children("step")) {
    CeinmsCalibrationStep step;
    step.dofs = words(st.child_value("dofs"));
    if (step.dofs.empty()) d.fail("<step>", "missing <dofs>");
    const pugi::xml_node obj = st.child("objectiveFunction");
    if (obj && !obj.child("minimizeTorqueError"))
      d.fail("<step><objectiveFunction>", "only <minimizeTorqueError/> is supported");
    for (pugi::xml_node p : st.child("parameterSet").children("parameter")) {
      CeinmsCalibrationParameter cp;
      cp.name = d.text(p, "name");
      const std::string where = "<parameter> " + cp.name;
      if (!known.count(cp.name))
        d.fail(where, "unsupported parameter (expected one of c1, c2, shapeFactor, optimalFibreLength, tendonSlackLength, "
                      "strengthCoefficient)");
      if (p.child("global")) {
        cp.assignment = CeinmsCalibrationParameter::Assignment::global;
      } else if (const pugi::xml_node sg = p.child("single")) {
        cp.assignment = CeinmsCalibrationParameter::Assignment::single;
        const auto list = words(sg.child_value());
        if (!list.empty()) cp.groups.push_back(list);
      } else if (const pugi::xml_node mg = p.child("muscleGroups")) {
        cp.assignment = CeinmsCalibrationParameter::Assignment::muscleGroups;
        for (pugi::xml_node m : mg.children("muscles")) cp.groups.push_back(words(m.child_value()));
        if (cp.groups.empty()) d.fail(where, "<muscleGroups> lists no <muscles>");
        for (const auto& g : cp.groups)
          if (g.empty()) d.fail(where, "an empty <muscles> group");
      } else {
        d.fail(where, "expected <global/>, <single/> or <muscleGroups>");
      }
      pugi::xml_node range;
      if ((range = p.child("absolute"))) cp.relative = false;
      else if ((range = p.child("relativeToSubjectValue"))) cp.relative = true;
      else d.fail(where, "expected <absolute> or <relativeToSubjectValue>");
      std::vector<double> v;
      std::istringstream in(range.child_value("range"));
      for (double x; in >> x;) v.push_back(x);
      if (v.size() != 2 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !(v[0] < v[1]))
        d.fail(where + " <range>", "expected two finite numbers, lower < upper");
      cp.lower = v[0];
      cp.upper = v[1];
      // The range keeps the parameter physical: lengths and strengths (and any relative factor)
      // above 0, the activation filter's C1, C2 within (−1, 1).
      const bool positive = cp.relative || cp.name == "optimalFibreLength" || cp.name == "tendonSlackLength" || cp.name == "strengthCoefficient";
      if (positive && !(cp.lower > 0))
        d.fail(where + " <range>", fmt::format("{} {:g} … {:g}: expected a lower bound > 0 (the {} of a muscle is positive)", cp.relative ? "factor" : "range",
                                               cp.lower, cp.upper, cp.name));
      if (!cp.relative && (cp.name == "c1" || cp.name == "c2") && !(cp.lower > -1 && cp.upper < 1))
        d.fail(where + " <range>", fmt::format("{:g} … {:g}: expected -1 < {} < 1 (a stable activation filter)", cp.lower, cp.upper, cp.name));
      step.parameters.push_back(std::move(cp));
    }
    if (step.parameters.empty()) d.fail("<step>", "empty <parameterSet>");
    s.steps.push_back(std::move(step));
  }
  if (s.steps.empty()) d.fail("<calibration>", "no <calibrationSteps><step>");
  for (const auto& t : words(r.child_value("trialSet"))) s.trialFiles.push_back(d.resolve(t));
  if (s.trialFiles.empty()) d.fail("<calibration>", "empty <trialSet>");
  return s;
}

CeinmsInputData readCeinmsInputData(const std::string& path) {
  Doc d(path);
  const pugi::xml_node r = d.root("inputData");
  CeinmsInputData in;
  in.lmtFile = d.path(r, "muscleTendonLengthFile");
  in.excitationsFile = d.path(r, "excitationsFile");
  in.externalTorquesFile = d.path(r, "externalTorquesFile");
  for (pugi::xml_node m : r.child("momentArmsFiles").children("momentArmsFile")) {
    const std::string dof = m.attribute("dofName").value();
    if (dof.empty()) d.fail("<momentArmsFile>", "missing the dofName attribute");
    in.momentArmsFiles.emplace_back(dof, d.resolve(std::string(text::trim(m.child_value()))));
  }
  if (in.momentArmsFiles.empty()) d.fail("<inputData>", "no <momentArmsFiles><momentArmsFile>");
  return in;
}

CeinmsTrialTables readCeinmsTrialTables(const CeinmsInputData& input, const std::vector<std::string>& dofs, const std::string& trial) {
  CeinmsTrialTables t;
  t.files = input;
  t.lmt = readCeinmsTable(input.lmtFile);
  t.excitations = readCeinmsTable(input.excitationsFile);
  t.externalTorques = readCeinmsTable(input.externalTorquesFile);
  for (const std::string& dof : dofs) {
    std::string file;
    for (const auto& [d, f] : input.momentArmsFiles)
      if (d == dof) file = f;
    if (file.empty()) throw InputError(inputMessage(trial, "<momentArmsFiles>", "no moment-arm file for DoF " + dof));
    t.momentArmFiles.push_back(file);
    t.momentArms.push_back(readCeinmsTable(file));
  }
  return t;
}

CeinmsExecutionSetup readCeinmsExecutionSetup(const std::string& path) {
  Doc d(path);
  const pugi::xml_node r = d.root("ceinms");
  CeinmsExecutionSetup s;
  s.subjectFile = d.path(r, "subjectFile");
  s.inputDataFile = d.path(r, "inputDataFile");
  s.executionFile = d.path(r, "executionFile");
  s.excitationGeneratorFile = d.path(r, "excitationGeneratorFile");
  s.outputDirectory = d.path(r, "outputDirectory");
  return s;
}

CeinmsExecution readCeinmsExecution(const std::string& path) {
  Doc d(path);
  const pugi::xml_node r = d.root("execution");
  const pugi::xml_node m = r.child("NMSmodel");
  if (!m) d.fail("<execution>", "missing <NMSmodel>");
  CeinmsExecution e;
  const pugi::xml_node type = m.child("type");
  if (type.child("openLoop")) {
    e.type = CeinmsExecution::Type::openLoop;
  } else if (const pugi::xml_node h = type.child("hybrid")) {
    e.type = CeinmsExecution::Type::hybrid;
    for (const char* name : {"alpha", "beta", "gamma"})
      if (!h.child(name)) d.fail("<hybrid>", std::string("missing <") + name + ">");
    e.alpha = d.number(h, "alpha", 0);
    e.beta = d.number(h, "beta", 0);
    e.gamma = d.number(h, "gamma", 0);
    if (e.alpha < 0 || e.beta < 0 || e.gamma < 0) d.fail("<hybrid>", "alpha, beta and gamma must not be negative");
    // CEINMS-RT and the manual name the lists trackedMuscles/predictedMuscles (ceinms.md §8).
    e.synthMtus = words(h.child("synthMTUs") ? h.child_value("synthMTUs") : h.child_value("predictedMuscles"));
    e.adjustMtus = words(h.child("adjustMTUs") ? h.child_value("adjustMTUs") : h.child_value("trackedMuscles"));
    if (e.synthMtus.empty() && e.adjustMtus.empty())
      d.fail("<hybrid>", "both <synthMTUs> and <adjustMTUs> are empty: nothing to optimise (use <openLoop/>)");
    for (const auto& a : e.adjustMtus)
      if (std::find(e.synthMtus.begin(), e.synthMtus.end(), a) != e.synthMtus.end())
        d.fail("<hybrid>", "MTU " + a + " is in both <synthMTUs> and <adjustMTUs>");
    if (const pugi::xml_node sa = h.child("algorithm").child("simulatedAnnealing")) {
      e.hasAnnealing = true;
      readAnnealing(d, sa, e);
    }
  } else {
    d.fail("<NMSmodel><type>", "expected <openLoop/> or <hybrid>");
  }
  if (const pugi::xml_node t = m.child("tendon")) {
    if (t.child("stiff")) e.tendon = CeinmsExecution::Tendon::stiff;
    else if (const pugi::xml_node ee = t.child("equilibriumElastic")) {
      e.tendon = CeinmsExecution::Tendon::equilibriumElastic;
      e.tendonTolerance = d.number(ee, "tolerance", e.tendonTolerance);
    } else if (t.child("integrationElastic")) {
      d.fail("<NMSmodel><tendon>", "<integrationElastic> is not supported (CEINMS wires it to no run mode either); use <stiff/> or <equilibriumElastic/>");
    } else {
      d.fail("<NMSmodel><tendon>", "expected <stiff/> or <equilibriumElastic/>");
    }
  }
  if (const pugi::xml_node a = m.child("activation"))
    if (!a.child("exponential")) d.fail("<NMSmodel><activation>", "only <exponential/> activation is supported");
  if (r.child("offline")) e.online = false;
  else if (r.child("online")) e.online = true;
  else d.fail("<execution>", "expected <online/> or <offline/>");
  if (e.type == CeinmsExecution::Type::hybrid && !e.online)
    d.fail("<execution><offline/>", "a hybrid execution runs <online/> only (CEINMS rejects offline hybrid too)");
  return e;
}

void writeCalibratedCeinmsSubject(const std::string& inputSubjectFile, const std::vector<CeinmsCalibratedMtu>& mtus,
                                  const std::string& calibrationFile, const std::string& outputPath) {
  Doc d(inputSubjectFile);
  pugi::xml_node root = d.root("subject");
  auto setNumber = [](pugi::xml_node mtu, const char* name, double v) {
    pugi::xml_node n = mtu.child(name);
    if (!n) n = mtu.append_child(name);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    n.text().set(buf);
  };
  for (const auto& m : mtus) {
    pugi::xml_node node;
    for (pugi::xml_node n : root.child("mtuSet").children("mtu"))
      if (text::trim(n.child_value("name")) == m.name) node = n;
    if (!node) d.fail("<mtuSet>", "no MTU named '" + m.name + "'");
    setNumber(node, "c1", m.c1);
    setNumber(node, "c2", m.c2);
    setNumber(node, "shapeFactor", m.shapeFactor);
    setNumber(node, "optimalFibreLength", m.optimalFibreLength);
    setNumber(node, "tendonSlackLength", m.tendonSlackLength);
    setNumber(node, "strengthCoefficient", m.strengthCoefficient);
  }
  root.remove_child("calibrationInfo");
  pugi::xml_node info = root.append_child("calibrationInfo").append_child("calibrated");
  info.append_child("startSubjectFile").text().set(inputSubjectFile.c_str());
  info.append_child("calibrationSequence").text().set(calibrationFile.c_str());
  detail::saveXml(d.doc, d.doc.document_element(), outputPath, "  ");
}

void writeCeinmsSubject(const CeinmsSubject& subject, const std::string& calibrationInfo, const std::string& outputPath) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("subject");
  auto number = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  auto list = [&](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : " ") + number(x);
    return s;
  };
  pugi::xml_node def = root.append_child("mtuDefault");
  def.append_child("emDelay").text().set(number(subject.emDelay).c_str());
  def.append_child("percentageChange").text().set(number(subject.percentageChange).c_str());
  def.append_child("damping").text().set(number(subject.damping).c_str());
  for (const auto& c : subject.curves) {
    pugi::xml_node n = def.append_child("curve");
    n.append_child("name").text().set(c.name.c_str());
    n.append_child("xPoints").text().set(list(c.x).c_str());
    n.append_child("yPoints").text().set(list(c.y).c_str());
  }
  pugi::xml_node set = root.append_child("mtuSet");
  for (const auto& m : subject.mtus) {
    pugi::xml_node n = set.append_child("mtu");
    n.append_child("name").text().set(m.name.c_str());
    const std::pair<const char*, double> values[] = {{"c1", m.c1}, {"c2", m.c2}, {"shapeFactor", m.shapeFactor},
                                                     {"optimalFibreLength", m.optimalFibreLength}, {"pennationAngle", m.pennationAngle},
                                                     {"tendonSlackLength", m.tendonSlackLength}, {"maxIsometricForce", m.maxIsometricForce},
                                                     {"strengthCoefficient", m.strengthCoefficient},
                                                     {"maxContractionVelocity", m.maxContractionVelocity}};
    for (const auto& [name, v] : values) {
      pugi::xml_node e = n.append_child(name);
      e.text().set(number(v).c_str());
      if (std::string(name) == "pennationAngle") e.append_attribute("unit") = "rad";
    }
    if (m.damping >= 0) n.append_child("damping").text().set(number(m.damping).c_str());
    if (m.emDelay >= 0) n.append_child("emDelay").text().set(number(m.emDelay).c_str());
  }
  pugi::xml_node dofs = root.append_child("dofSet");
  for (const auto& d : subject.dofs) {
    pugi::xml_node n = dofs.append_child("dof");
    n.append_child("name").text().set(d.name.c_str());
    std::string names;
    for (const auto& m : d.mtuNames) names += (names.empty() ? "" : " ") + m;
    n.append_child("mtuNameSet").text().set(names.c_str());
  }
  if (!calibrationInfo.empty())
    root.append_child("calibrationInfo").append_child("calibrated").append_child("calibrationSequence").text().set(calibrationInfo.c_str());
  detail::saveXml(doc, root, outputPath, "  ");
}

}  // namespace myoknee::io
