// Reading OpenSim ScaleTool setup files.
#include "myoknee/io/scale_settings.h"

#include "myoknee/error.h"
#include "myoknee/version.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/tool_settings_xml.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

namespace myoknee::io {
namespace {

using detail::XmlFile;

/// The objects of a Set element (<X><objects>…</objects></X>), or the element itself.
pugi::xml_node objectsOf(pugi::xml_node set) {
  pugi::xml_node o = set.child("objects");
  return o ? o : set;
}

/// Two increasing finite numbers.
std::array<double, 2> timeRange(const XmlFile& f, pugi::xml_node c) {
  const std::vector<double> v = detail::numbers(f, c);
  if (v.size() != 2 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || v[0] > v[1])
    detail::fail(f, c, "expected two increasing times (start end)");
  return {v[0], v[1]};
}

ScaleMeasurement readMeasurement(const XmlFile& f, pugi::xml_node m) {
  ScaleMeasurement out;
  out.name = detail::nameOf(m);
  out.where = detail::where(f, m);
  for (pugi::xml_node c : m.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    if (n == "apply") out.apply = detail::boolValue(f, c);
    else if (n == "MarkerPairSet") {
      for (pugi::xml_node p : objectsOf(c).children("MarkerPair")) {
        const std::vector<std::string> names = detail::childWords(p, "markers");
        if (names.size() != 2) detail::fail(f, p, "expected <markers> with two marker names");
        out.markerPairs.push_back({names[0], names[1]});
      }
    } else if (n == "BodyScaleSet") {
      for (pugi::xml_node b : objectsOf(c).children("BodyScale")) {
        ScaleMeasurement::BodyAxes ba;
        ba.body = detail::nameOf(b);
        if (ba.body.empty()) detail::fail(f, b, "a BodyScale needs a name attribute (the body)");
        for (const std::string& a : detail::childWords(b, "axes")) {
          if (a == "X" || a == "x") ba.axes[0] = true;
          else if (a == "Y" || a == "y") ba.axes[1] = true;
          else if (a == "Z" || a == "z") ba.axes[2] = true;
          else detail::fail(f, b.child("axes"), "expected axes among X Y Z, found '" + a + "'");
        }
        out.bodies.push_back(ba);
      }
    } else detail::fail(f, c, "an element of a Measurement (apply, MarkerPairSet, BodyScaleSet), found <" + n + ">");
  }
  if (out.apply && out.markerPairs.empty()) detail::fail(f, m, "an applied Measurement needs at least one MarkerPair");
  return out;
}

ManualScale readManualScale(const XmlFile& f, pugi::xml_node s) {
  ManualScale out;
  out.where = detail::where(f, s);
  out.body = detail::childText(s, "segment");
  if (out.body.empty()) detail::fail(f, s, "a Scale needs a <segment> (the body)");
  const pugi::xml_node scales = s.child("scales");
  const std::vector<double> v = scales ? detail::numbers(f, scales) : std::vector<double>{};
  if (v.size() != 3 || !(v[0] > 0 && v[1] > 0 && v[2] > 0) || !std::isfinite(v[0] + v[1] + v[2]))
    detail::fail(f, scales ? scales : s, "expected <scales> with three positive numbers");
  for (double x : v)
    if (!(x >= kMinScaleFactor && x <= kMaxScaleFactor))
      detail::fail(f, scales, fmt::format("scale factor {:g}: expected factors from {:g} to {:g} (a tenth to ten times the generic body)", x,
                                          kMinScaleFactor, kMaxScaleFactor));
  out.factors = model::Vec3(v[0], v[1], v[2]);
  out.apply = detail::childBool(f, s, "apply", true);
  return out;
}

}  // namespace

ScaleSettings readScaleSettings(const std::string& path) {
  ScaleSettings s;
  s.file = path;
  detail::ToolSettingsXml opened(path, {"ScaleTool"}, "a <ScaleTool> element", s.notes);
  const XmlFile& f = opened.xml;
  const pugi::xml_node tool = opened.tool;
  s.name = detail::nameOf(tool);
  const auto file = [&](pugi::xml_node c, std::string& name, std::string& resolved) {
    name = detail::fileText(c);
    resolved = opened.resolve(name);
  };
  const auto unknown = [&](pugi::xml_node c, const char* owner) {
    detail::fail(f, c, fmt::format("an element of {} that myoknee knows, found <{}>", owner, c.name()));
  };

  for (pugi::xml_node c : tool.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    if (n == "mass") {
      s.mass = detail::oneNumber(f, c);
      if (!std::isfinite(s.mass) || s.mass > kMaxSubjectMass)
        detail::fail(f, c, fmt::format("mass {:g} kg: expected a subject's mass, at most {:g} kg (≤ 0: none)", s.mass, kMaxSubjectMass));
    } else if (n == "height" || n == "age" || n == "notes") {
      opened.note(c, "informational (OpenSim does not use it for scaling); not applied");
    } else if (n == "GenericModelMaker") {
      for (pugi::xml_node g : c.children()) {
        if (g.type() != pugi::node_element) continue;
        const std::string gn = g.name();
        if (gn == "model_file") file(g, s.modelFile, s.modelPath);
        else if (gn == "marker_set_file") file(g, s.markerSetFile, s.markerSetPath);
        else unknown(g, "GenericModelMaker");
      }
    } else if (n == "ModelScaler") {
      for (pugi::xml_node m : c.children()) {
        if (m.type() != pugi::node_element) continue;
        const std::string mn = m.name();
        if (mn == "apply") s.scalerApply = detail::boolValue(f, m);
        else if (mn == "scaling_order") {
          for (const std::string& w : detail::childWords(c, "scaling_order")) {
            if (w == "measurements") s.scalingOrder.push_back(ScaleSettings::Step::Measurements);
            else if (w == "manualScale") s.scalingOrder.push_back(ScaleSettings::Step::ManualScale);
            else detail::fail(f, m, "expected scaling_order words 'measurements' and/or 'manualScale', found '" + w + "'");
          }
        } else if (mn == "MeasurementSet") {
          for (pugi::xml_node x : objectsOf(m).children("Measurement")) s.measurements.push_back(readMeasurement(f, x));
        } else if (mn == "ScaleSet") {
          for (pugi::xml_node x : objectsOf(m).children("Scale")) s.manualScales.push_back(readManualScale(f, x));
        } else if (mn == "marker_file") file(m, s.scalerMarkerFile, s.scalerMarkerPath);
        else if (mn == "time_range") s.scalerTimeRange = timeRange(f, m);
        else if (mn == "preserve_mass_distribution") s.preserveMassDistribution = detail::boolValue(f, m);
        else if (mn == "output_model_file") file(m, s.scaledModelFile, s.scaledModelPath);
        else if (mn == "output_scale_file") file(m, s.scaleFile, s.scalePath);
        else unknown(m, "ModelScaler");
      }
    } else if (n == "MarkerPlacer") {
      for (pugi::xml_node m : c.children()) {
        if (m.type() != pugi::node_element) continue;
        const std::string mn = m.name();
        if (mn == "apply") s.placerApply = detail::boolValue(f, m);
        else if (mn == "IKTaskSet") s.tasks = detail::readIKTaskSetElement(f, m);
        else if (mn == "marker_file") file(m, s.placerMarkerFile, s.placerMarkerPath);
        else if (mn == "coordinate_file") {
          if (!detail::fileText(m).empty())
            detail::fail(f, m, "no coordinate_file: myoknee's marker placement does not read one yet (leave it Unassigned)");
        } else if (mn == "time_range") s.placerTimeRange = timeRange(f, m);
        else if (mn == "output_motion_file") file(m, s.motionFile, s.motionPath);
        else if (mn == "output_model_file") file(m, s.placedModelFile, s.placedModelPath);
        else if (mn == "output_marker_file") file(m, s.markersFile, s.markersPath);
        else if (mn == "max_marker_movement") s.maxMarkerMovement = detail::oneNumber(f, m);
        else unknown(m, "MarkerPlacer");
      }
    } else {
      unknown(c, "ScaleTool");
    }
  }
  const auto orTool = [&](const char* child) { return tool.child(child) ? tool.child(child) : tool; };
  if (s.scalerApply && s.scalingOrder.empty() && (!s.measurements.empty() || !s.manualScales.empty()))
    detail::fail(f, orTool("ModelScaler"), "a <scaling_order> naming measurements and/or manualScale");
  bool measuring = false;
  for (const auto& st : s.scalingOrder) measuring = measuring || st == ScaleSettings::Step::Measurements;
  if (s.scalerApply && measuring && s.scalerMarkerPath.empty())
    detail::fail(f, orTool("ModelScaler"), "a <marker_file> for measurement-based scaling");
  if (s.placerApply && s.placerMarkerPath.empty())
    detail::fail(f, orTool("MarkerPlacer"), "a <marker_file> for marker placement (or apply false)");
  if (s.scalerApply && s.preserveMassDistribution && !(s.mass > 0))
    detail::fail(f, orTool("mass"), "a positive <mass> with preserve_mass_distribution true");
  return s;
}

std::vector<ManualScale> readScaleSet(const std::string& path) {
  XmlFile f;
  detail::loadXml(path, f);
  const pugi::xml_node set = f.doc.document_element().find_node([](pugi::xml_node n) { return std::string(n.name()) == "ScaleSet"; });
  if (!set) throw InputError(inputMessage(path, "", "a <ScaleSet> element"));
  std::vector<ManualScale> out;
  for (pugi::xml_node x : objectsOf(set).children("Scale")) out.push_back(readManualScale(f, x));
  return out;
}

void writeScaleSet(const std::vector<std::string>& bodies, const std::vector<model::Vec3>& factors, const std::string& path) {
  AtomicFile out(path);
  std::ostream& o = out.stream();
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n" << xmlWrittenByComment() << "\n<OpenSimDocument Version=\"40000\">\n\t<ScaleSet name=\"ScaleSet\">\n\t\t<objects>\n";
  const auto scale = [&](const std::string& body, const model::Vec3& s) {
    o << fmt::format("\t\t\t<Scale>\n\t\t\t\t<scales> {:.17g} {:.17g} {:.17g}</scales>\n\t\t\t\t<segment>{}</segment>\n"
                     "\t\t\t\t<apply>true</apply>\n\t\t\t</Scale>\n",
                     s[0], s[1], s[2], body);
  };
  scale("ground", model::Vec3::Ones());
  for (size_t i = 0; i < bodies.size(); ++i) scale(bodies[i], factors[i]);
  o << "\t\t</objects>\n\t\t<groups />\n\t</ScaleSet>\n</OpenSimDocument>\n";
  if (!o) throw InputError(inputMessage(path, "", "cannot write the file"));
  out.commit();
}

}  // namespace myoknee::io
