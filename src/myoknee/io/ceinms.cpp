#include "myoknee/io/ceinms.h"

#include "myoknee/io/osim_xml.h"

#include <fmt/format.h>
#include <pugixml.hpp>

#include <cmath>
#include <string_view>

#include "myoknee/error.h"
#include "myoknee/io/text_scan.h"
#include "myoknee/units.h"

namespace myoknee::io {
namespace {

// Splits `line` into whitespace-separated fields (into `out`, cleared first).
void fields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && text::isSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !text::isSpace(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

std::vector<double> numbers(const std::string& file, const std::string& where, std::string_view s) {
  std::vector<std::string_view> f;
  fields(s, f);
  std::vector<double> v;
  for (auto t : f) {
    double x = 0;
    if (text::parseDouble(t, x) != text::NumberStatus::ok || !std::isfinite(x))
      throw InputError(inputMessage(file, where, "expected a finite number, found " + text::inQuotes(t)));
    v.push_back(x);
  }
  return v;
}

struct Xml {
  std::string file;
  pugi::xml_document doc;
  explicit Xml(const std::string& path) : file(path) {
    const std::string bytes = text::readFile(path);
    detail::parseXml(path, bytes, doc);
  }
  double number(pugi::xml_node parent, const char* name, double fallback, bool required) const {
    const pugi::xml_node n = parent.child(name);
    if (!n) {
      if (required) throw InputError(inputMessage(file, std::string("<") + parent.name() + ">", std::string("missing <") + name + ">"));
      return fallback;
    }
    double v = 0;
    const std::string_view s = text::trim(n.child_value());
    if (text::parseDouble(s, v) != text::NumberStatus::ok || !std::isfinite(v))
      throw InputError(inputMessage(file, std::string("<") + name + ">", "expected a finite number, found " + text::inQuotes(s)));
    return v;
  }
};

/// The MTU's parameters within their physical ranges: lengths, force and strength > 0, pennation in
/// [0, 90°), the activation filter's −1 < C1, C2 < 1 (stable). A negative tendon slack length was
/// read, calibrated and written back as if it were a muscle.
void requirePhysicalMtu(const CeinmsMtuSpec& m, const std::string& file) {
  auto need = [&](bool ok, const char* element, double v, const char* range) {
    if (!ok) throw InputError(inputMessage(file, std::string("<") + element + ">", fmt::format("{:g}: expected {}", v, range)));
  };
  need(m.optimalFibreLength > 0, "optimalFibreLength", m.optimalFibreLength, "a length > 0 m");
  need(m.tendonSlackLength > 0, "tendonSlackLength", m.tendonSlackLength, "a length > 0 m");
  need(m.maxIsometricForce > 0, "maxIsometricForce", m.maxIsometricForce, "a force > 0 N");
  need(m.strengthCoefficient > 0, "strengthCoefficient", m.strengthCoefficient, "a factor > 0");
  need(m.pennationAngle >= 0 && m.pennationAngle < 0.5 * kPi, "pennationAngle", m.pennationAngle * kRadToDeg, "an angle from 0 to below 90 degrees");
  need(m.c1 > -1 && m.c1 < 1, "c1", m.c1, "-1 < c1 < 1 (a stable activation filter)");
  need(m.c2 > -1 && m.c2 < 1, "c2", m.c2, "-1 < c2 < 1 (a stable activation filter)");
  need(m.maxContractionVelocity > 0, "maxContractionVelocity", m.maxContractionVelocity, "a speed > 0 (optimal fibre lengths per second)");
}

std::vector<std::string> splitWords(const char* s) {
  std::vector<std::string> w;
  std::string cur;
  for (const char* p = s; *p; ++p) {
    if (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') {
      if (!cur.empty()) w.push_back(cur), cur.clear();
    } else {
      cur += *p;
    }
  }
  if (!cur.empty()) w.push_back(cur);
  return w;
}

}  // namespace

Table readCeinmsTable(const std::string& path) {
  const std::string content = text::readFile(path);
  text::LineReader lines(content);
  std::string_view line;
  long declaredColumns = -1, declaredRows = -1;
  std::vector<std::string_view> f;
  Table t;
  t.source = path;
  std::vector<double> values;
  bool haveLabels = false;
  while (lines.next(line)) {
    if (text::isBlank(line)) continue;
    fields(line, f);
    const std::string where = text::lineRef(lines.lineNumber());
    if (!haveLabels) {
      if (f[0] == "datacolumns" || f[0] == "datarows") {
        long v = 0;
        if (f.size() != 2 || !text::parseCount(f[1], v))
          throw InputError(inputMessage(path, where, "expected '" + std::string(f[0]) + " <count>'"));
        (f[0] == "datacolumns" ? declaredColumns : declaredRows) = v;
        continue;
      }
      if (f[0] == "endheader") continue;
      if (f[0] != "time" && f[0] != "Time" && lines.lineNumber() == 1 && declaredColumns < 0 && declaredRows < 0)
        continue;  // a name line before the header ("CEINMS output" in CEINMS's own .sto files)
      if (f[0] != "time" && f[0] != "Time")
        throw InputError(inputMessage(path, where, "expected the label row starting with 'time'"));
      if (declaredColumns >= 0 && static_cast<long>(f.size()) != declaredColumns)
        throw InputError(inputMessage(path, where, "the label row has " + std::to_string(f.size()) +
                                                       " columns but datacolumns is " + std::to_string(declaredColumns)));
      for (std::size_t i = 1; i < f.size(); ++i) t.labels.emplace_back(f[i]);
      haveLabels = true;
      continue;
    }
    if (f.size() != t.labels.size() + 1)
      throw InputError(inputMessage(path, where, "expected " + std::to_string(t.labels.size() + 1) + " values, found " +
                                                     std::to_string(f.size())));
    for (std::size_t i = 0; i < f.size(); ++i) {
      double x = 0;
      if (text::parseDouble(f[i], x) != text::NumberStatus::ok || !std::isfinite(x))
        throw InputError(inputMessage(path, where, "expected a finite number, found " + text::inQuotes(f[i])));
      if (i == 0) t.time.push_back(x); else values.push_back(x);
    }
  }
  if (!haveLabels) throw InputError(inputMessage(path, "", "no label row starting with 'time'"));
  if (declaredRows >= 0 && static_cast<long>(t.time.size()) != declaredRows)
    throw InputError(inputMessage(path, "", "datarows is " + std::to_string(declaredRows) + " but the file has " +
                                                std::to_string(t.time.size()) + " rows"));
  t.data = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), static_cast<Eigen::Index>(t.time.size()), static_cast<Eigen::Index>(t.labels.size()));
  return t;
}

CeinmsSubject readCeinmsSubject(const std::string& path, bool anglesInDegrees) {
  Xml x(path);
  const pugi::xml_node root = x.doc.child("subject");
  if (!root) throw InputError(inputMessage(path, "", "expected a <subject> root element"));
  CeinmsSubject s;
  if (const pugi::xml_node d = root.child("mtuDefault")) {
    s.emDelay = x.number(d, "emDelay", 0, false);
    s.percentageChange = x.number(d, "percentageChange", 0.15, false);
    s.damping = x.number(d, "damping", 0.1, false);
    for (pugi::xml_node c : d.children("curve")) {
      CeinmsCurveSpec cs;
      cs.name = std::string(text::trim(c.child_value("name")));
      cs.x = numbers(path, "curve " + cs.name, c.child_value("xPoints"));
      cs.y = numbers(path, "curve " + cs.name, c.child_value("yPoints"));
      if (cs.x.size() != cs.y.size() || cs.x.size() < 2)
        throw InputError(inputMessage(path, "curve " + cs.name, "xPoints and yPoints need the same number (>= 2) of values"));
      s.curves.push_back(std::move(cs));
    }
  }
  const pugi::xml_node set = root.child("mtuSet");
  if (!set) throw InputError(inputMessage(path, "<subject>", "missing <mtuSet>"));
  for (pugi::xml_node n : set.children("mtu")) {
    CeinmsMtuSpec m;
    m.name = std::string(text::trim(n.child_value("name")));
    if (m.name.empty()) throw InputError(inputMessage(path, "<mtu>", "missing <name>"));
    const std::string where = "mtu " + m.name;
    try {
      m.c1 = x.number(n, "c1", 0, true);
      m.c2 = x.number(n, "c2", 0, true);
      m.shapeFactor = x.number(n, "shapeFactor", 0, true);
      m.optimalFibreLength = x.number(n, "optimalFibreLength", 0, true);
      m.pennationAngle = x.number(n, "pennationAngle", 0, true);
      const std::string unit = n.child("pennationAngle").attribute("unit").value();
      if (unit == "deg" || (unit.empty() && anglesInDegrees)) m.pennationAngle *= kDegToRad;
      m.tendonSlackLength = x.number(n, "tendonSlackLength", 0, true);
      m.maxIsometricForce = x.number(n, "maxIsometricForce", 0, true);
      m.strengthCoefficient = x.number(n, "strengthCoefficient", 1, true);
      m.maxContractionVelocity = x.number(n, "maxContractionVelocity", 10, false);
      m.damping = x.number(n, "damping", -1, false);
      m.emDelay = x.number(n, "emDelay", -1, false);
      requirePhysicalMtu(m, path);
    } catch (const InputError& e) {
      // "<file>: mtu <name>: <element>: what", the file first as in every message.
      std::string what = e.what();
      if (what.rfind(path + ": ", 0) == 0) what = what.substr(path.size() + 2);
      throw InputError(inputMessage(path, where, what));
    }
    s.mtus.push_back(std::move(m));
  }
  if (const pugi::xml_node dofs = root.child("dofSet")) {
    for (pugi::xml_node d : dofs.children("dof")) {
      CeinmsDofSpec ds;
      ds.name = std::string(text::trim(d.child_value("name")));
      ds.mtuNames = splitWords(d.child_value("mtuNameSet"));
      for (const auto& name : ds.mtuNames) {
        bool found = false;
        for (const auto& m : s.mtus) found = found || m.name == name;
        if (!found) throw InputError(inputMessage(path, "dof " + ds.name, "unknown MTU '" + name + "' in <mtuNameSet>"));
      }
      s.dofs.push_back(std::move(ds));
    }
  }
  return s;
}

CeinmsExcitationMap readCeinmsExcitationMap(const std::string& path) {
  Xml x(path);
  CeinmsExcitationMap map;
  auto inputIndex = [&](const std::string& name, const std::string& where) {
    for (std::size_t i = 0; i < map.inputs.size(); ++i)
      if (map.inputs[i] == name) return static_cast<int>(i);
    throw InputError(inputMessage(path, where, "unknown input signal '" + name + "'"));
  };
  if (const pugi::xml_node root = x.doc.child("emgGenerator")) {  // 2013 form
    for (pugi::xml_node e : root.child("experimental").children("emg")) map.inputs.emplace_back(e.attribute("id").value());
    map.outputs = splitWords(root.child_value("output"));
    if (map.inputs.empty() || map.outputs.empty())
      throw InputError(inputMessage(path, "<emgGenerator>", "expected <experimental> signals and an <output> list"));
    for (const auto& out : map.outputs) {
      std::vector<CeinmsExcitationMap::Term> terms;
      pugi::xml_node rule;
      for (pugi::xml_node e : root.child("mapping").children("emg"))
        if (out == e.attribute("id").value()) rule = e;
      const std::string where = "excitation " + out;
      if (!rule) {
        terms.push_back({inputIndex(out, where), 1.0});
      } else {
        const std::string op = rule.attribute("operation").value();
        const auto names = splitWords(rule.child_value());
        if (op == "nil") {
        } else if (op == "assign" && names.size() == 1) {
          terms.push_back({inputIndex(names[0], where), 1.0});
        } else if (op == "mean" && !names.empty()) {
          for (const auto& n : names) terms.push_back({inputIndex(n, where), 1.0 / names.size()});
        } else {
          throw InputError(inputMessage(path, where, "expected operation assign (one signal), mean (signals) or nil"));
        }
      }
      map.terms.push_back(std::move(terms));
    }
    return map;
  }
  const pugi::xml_node root = x.doc.child("excitationGenerator");
  if (!root) throw InputError(inputMessage(path, "", "expected an <emgGenerator> or <excitationGenerator> root element"));
  map.inputs = splitWords(root.child_value("inputSignals"));
  for (pugi::xml_node e : root.child("mapping").children("excitation")) {
    const std::string id = e.attribute("id").value();
    std::vector<CeinmsExcitationMap::Term> terms;
    for (pugi::xml_node in : e.children("input")) {
      const pugi::xml_attribute w = in.attribute("weight");
      if (!w) throw InputError(inputMessage(path, "excitation " + id, "<input> needs a weight attribute"));
      terms.push_back({inputIndex(std::string(text::trim(in.child_value())), "excitation " + id), w.as_double()});
    }
    map.outputs.push_back(id);
    map.terms.push_back(std::move(terms));
  }
  return map;
}

}  // namespace myoknee::io
