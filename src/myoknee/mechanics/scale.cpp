// Model scaling as OpenSim's ScaleTool does it (scale.h).
#include "myoknee/mechanics/scale.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/frame_table.h"
#include "myoknee/muscle/path.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <memory>
#include <set>

namespace myoknee::mechanics {
namespace {

using model::Vec3;

/// Realizes the default pose (default coordinate values, couplers applied).
void realizeDefaultPose(const model::Model& model, model::Data& data) {
  for (size_t i = 0; i < model.coordinates().size(); ++i) data.q[static_cast<Eigen::Index>(i)] = model.coordinates()[i].defaultValue;
  model::applyCouplers(model, data.q);
  model::calcPositionKinematics(model, data);
}

/// Mean distance between two marker columns over rows [first, last], frames where both are present.
double meanDistance(const MarkerTable& t, int a, int b, Eigen::Index first, Eigen::Index last, int& frames) {
  double sum = 0;
  frames = 0;
  for (Eigen::Index r = first; r <= last; ++r) {
    if (!markerPresent(t, r, a) || !markerPresent(t, r, b)) continue;
    sum += (t.position(r, a) - t.position(r, b)).norm();
    ++frames;
  }
  return frames > 0 ? sum / frames : 0.0;
}

/// Index of each spec frame's body (−1 for ground), following frames through their parents.
class FrameBodies {
 public:
  explicit FrameBodies(const model::ModelSpec& spec) : spec_(spec) {
    for (size_t i = 0; i < spec.bodies.size(); ++i) body_[spec.bodies[i].name] = static_cast<int>(i);
    for (size_t i = 0; i < spec.frames.size(); ++i) frame_[spec.frames[i].name] = i;
  }
  /// The body a frame (or body, or ground) is fixed on; −1 for ground. Throws for unknown names.
  int bodyOf(const std::string& name, const std::string& context) const {
    std::string n = name;
    for (int depth = 0; depth < 64; ++depth) {
      if (n == "ground" || n == "/ground") return -1;
      if (auto b = body_.find(n); b != body_.end()) return b->second;
      if (n.rfind("/bodyset/", 0) == 0)
        if (auto b = body_.find(n.substr(9)); b != body_.end()) return b->second;
      const auto f = frame_.find(n);
      if (f == frame_.end()) break;
      n = spec_.frames[f->second].parent;
    }
    throw InputError(inputMessage(spec_.file, context, "a frame or body of the model (got '" + name + "')"));
  }

 private:
  const model::ModelSpec& spec_;
  std::map<std::string, int> body_;
  std::map<std::string, size_t> frame_;
};

bool equalFactors(const Vec3& s) {
  const auto eq = [](double a, double b) { return std::fabs(std::fabs(a) - std::fabs(b)) <= 1e-12 * std::fabs(a); };
  return eq(s[0], s[1]) && eq(s[0], s[2]);
}

/// OpenSim's Body::scaleInertialProperties: inertia (about the COM) × s² for equal factors (× the
/// mass factor when the mass is scaled); otherwise the body is taken as a cylinder about its
/// smallest principal-diagonal axis, whose radius and length are scaled.
void scaleInertia(model::BodySpec& b, const Vec3& s, bool scaleMass) {
  const double unscaledMass = b.mass;
  const double massFactor = std::fabs(s[0] * s[1] * s[2]);
  if (scaleMass) b.mass *= massFactor;
  auto& I = b.inertia;  // xx yy zz xy xz yz
  if (b.mass <= 1e-16) {
    I.fill(0.0);
    return;
  }
  if (equalFactors(s)) {
    const double k = s[0] * s[0] * (scaleMass ? massFactor : 1.0);
    for (double& v : I) v *= k;
    return;
  }
  // The cylinder's axis: the smallest diagonal element.
  const int axis = I[0] <= I[1] ? (I[0] <= I[2] ? 0 : 2) : (I[1] <= I[2] ? 1 : 2);
  const double rTerm = 2.0 * I[axis] / unscaledMass;
  const double radius = rTerm < 0 ? 0.0 : std::sqrt(rTerm);
  const int other = axis == 0 ? 1 : 0;
  const double lTerm = 12.0 * (I[other] - 0.25 * unscaledMass * radius * radius) / unscaledMass;
  const double length = (lTerm < 0 ? 0.0 : std::sqrt(lTerm)) * s[axis];
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  const double r2 = radius * s[a1] * radius * s[a2];
  I[axis] = 0.5 * b.mass * r2;
  I[a1] = I[a2] = b.mass * (length * length / 12.0 + 0.25 * r2);
  I[3] *= (s[0] + s[1]) / 2.0;
  I[4] *= (s[0] + s[2]) / 2.0;
  I[5] *= (s[1] + s[2]) / 2.0;
}

/// A translation function multiplied by `k` (OpenSim wraps it in a MultiplierFunction, or
/// multiplies the scale of one it already is).
model::FunctionSpec multiplied(const model::FunctionSpec& f, double k) {
  if (f.kind == model::FunctionSpec::Kind::Multiplier) {
    model::FunctionSpec m = f;
    m.scale *= k;
    return m;
  }
  model::FunctionSpec m;
  m.kind = model::FunctionSpec::Kind::Multiplier;
  m.scale = k;
  m.inner = std::make_shared<const model::FunctionSpec>(f);
  return m;
}

void scalePath(model::PathSpec& path, const FrameBodies& fb, const std::vector<Vec3>& s, const std::string& owner) {
  for (auto& p : path.points) {
    if (p.kind == model::PathPointSpec::Kind::Moving)
      throw InputError(inputMessage(owner, "path point " + p.name, "no MovingPathPoint: myoknee does not scale them yet"));
    const int b = fb.bodyOf(p.frame, owner + " path point " + p.name);
    if (b >= 0) p.location = p.location.cwiseProduct(s[static_cast<size_t>(b)]);
  }
}

}  // namespace

std::vector<SimTK::Vec3> calcDefaultMarkerPositions(const model::Model& model) {
  model::Data data(model);
  realizeDefaultPose(model, data);
  calcMarkerPositions(model, data);
  return data.markers_G;
}

BodyScales calcBodyScales(const model::Model& model, const io::ScaleSettings& settings, const MarkerTable* markers) {
  const model::ModelSpec& spec = model.spec();
  BodyScales out;
  out.factors.assign(spec.bodies.size(), Vec3::Ones());
  std::map<std::string, size_t> bodyIndex;
  for (size_t i = 0; i < spec.bodies.size(); ++i) bodyIndex[spec.bodies[i].name] = i;
  const auto bodyOf = [&](const std::string& name, const std::string& where) {
    const auto it = bodyIndex.find(name);
    if (it == bodyIndex.end()) throw InputError(inputMessage(settings.file, where, "a body of model " + model.name() + " (got '" + name + "')"));
    return it->second;
  };
  if (!settings.scalerApply) return out;
  std::vector<SimTK::Vec3> modelMarkers;
  for (const auto step : settings.scalingOrder) {
    if (step == io::ScaleSettings::Step::ManualScale) {
      for (const auto& m : settings.manualScales)
        if (m.apply) out.factors[bodyOf(m.body, m.where)] = m.factors;
      continue;
    }
    if (!markers) throw InputError(inputMessage(settings.file, "ModelScaler", "a marker file for the measurements"));
    if (modelMarkers.empty()) modelMarkers = calcDefaultMarkerPositions(model);
    const auto [first, last] = frameRange(*markers, settings.scalerTimeRange[0], settings.scalerTimeRange[1]);
    for (const auto& m : settings.measurements) {
      if (!m.apply) continue;
      MeasurementResult r;
      r.name = m.name;
      double sum = 0;
      for (const auto& pair : m.markerPairs) {
        const auto a = model.findMarker(pair[0]), b = model.findMarker(pair[1]);
        for (const auto& [id, name] : {std::pair{a, pair[0]}, std::pair{b, pair[1]}})
          if (!id) throw InputError(inputMessage(settings.file, m.where, "a marker of model " + model.name() + " (got '" + name + "')"));
        const int ca = markers->marker(pair[0]), cb = markers->marker(pair[1]);
        for (const auto& [c, name] : {std::pair{ca, pair[0]}, std::pair{cb, pair[1]}})
          if (c < 0) throw InputError(inputMessage(settings.file, m.where, "a marker of " + markers->source + " (got '" + name + "')"));
        int frames = 0;
        const double exp = meanDistance(*markers, ca, cb, first, last, frames);
        if (frames == 0)
          throw InputError(inputMessage(markers->source, m.where, fmt::format("a frame in the time range where both {} and {} are present", pair[0], pair[1])));
        const double mod = (modelMarkers[a->value] - modelMarkers[b->value]).norm();
        if (!(mod > 0)) throw InputError(inputMessage(settings.file, m.where, fmt::format("markers {} and {} apart in the model", pair[0], pair[1])));
        r.experimentalDistance.push_back(exp);
        r.modelDistance.push_back(mod);
        sum += exp / mod;
      }
      r.factor = sum / static_cast<double>(m.markerPairs.size());
      if (!(r.factor >= io::kMinScaleFactor && r.factor <= io::kMaxScaleFactor))
        throw InputError(inputMessage(markers->source, m.where, fmt::format("scale factor {:.4g} (experimental / model marker distance): expected "
                                      "{:g} to {:g}; are the marker file's Units right?", r.factor, io::kMinScaleFactor, io::kMaxScaleFactor)));
      for (const auto& ba : m.bodies) {
        Vec3& f = out.factors[bodyOf(ba.body, m.where)];
        for (int k = 0; k < 3; ++k)
          if (ba.axes[static_cast<size_t>(k)]) f[k] = r.factor;
      }
      out.measurements.push_back(std::move(r));
    }
  }
  return out;
}

model::ModelSpec scaleModelSpec(const model::ModelSpec& spec, const BodyScales& scales, bool preserveMassDistribution,
                                double subjectMass) {
  model::ModelSpec out = spec;
  const FrameBodies fb(spec);
  const std::vector<Vec3>& s = scales.factors;
  const auto factorOf = [&](const std::string& frame, const std::string& context) {
    const int b = fb.bodyOf(frame, context);
    return b < 0 ? Vec3(Vec3::Ones()) : s[static_cast<size_t>(b)];
  };
  // Bodies: centre of mass and inertia (masses by volume unless the distribution is preserved).
  for (size_t i = 0; i < out.bodies.size(); ++i) {
    out.bodies[i].massCenter = out.bodies[i].massCenter.cwiseProduct(s[i]);
    scaleInertia(out.bodies[i], s[i], !preserveMassDistribution);
  }
  if (preserveMassDistribution && subjectMass > 0) {
    double total = 0;
    for (const auto& b : out.bodies) total += b.mass;
    const double k = subjectMass / total;
    for (auto& b : out.bodies) {
      b.mass *= k;
      for (double& v : b.inertia) v *= k;
    }
  }
  // Frames fixed on bodies, markers.
  for (auto& f : out.frames) f.translation = f.translation.cwiseProduct(factorOf(f.parent, "frame " + f.name));
  for (auto& m : out.markers) m.location = m.location.cwiseProduct(factorOf(m.frame, "marker " + m.name));
  // CustomJoint translations: the parent body's factor along the axis.
  for (auto& j : out.joints) {
    if (j.type != model::JointType::Custom) continue;
    const int b = fb.bodyOf(j.parentFrame, "joint " + j.name);
    if (b < 0) continue;
    for (int a = 3; a < 6; ++a) {
      auto& ax = j.axes[static_cast<size_t>(a)];
      ax.function = multiplied(ax.function, ax.axis.dot(s[static_cast<size_t>(b)]));
    }
  }
  // Wrap objects: their frame's origin; sizes only for equal factors.
  for (auto& w : out.wrapObjects) {
    const Vec3 f = factorOf(w.frame, "wrap object " + w.name);
    w.translation = w.translation.cwiseProduct(f);
    if (!equalFactors(f))
      throw InputError(inputMessage(spec.file, "wrap object " + w.name,
                                    fmt::format("equal scale factors on its body (got {} {} {}): myoknee scales wrap objects only uniformly yet", f[0], f[1], f[2])));
    w.dimensions *= f[0];
    w.radius *= f[0];
    w.length *= f[0];
    w.innerRadius *= f[0];
    w.outerRadius *= f[0];
  }
  // Contact meshes would need their triangles scaled: only unscaled bodies are allowed.
  for (const auto& c : out.contactMeshes) {
    const Vec3 f = factorOf(c.frame, "contact mesh " + c.name);
    if ((f - Vec3::Ones()).cwiseAbs().maxCoeff() > 0)
      throw InputError(inputMessage(spec.file, "contact mesh " + c.name, "a body that is not scaled: myoknee does not scale contact meshes yet"));
  }
  for (auto& m : out.muscles) scalePath(m.path, fb, s, "muscle " + m.name);
  for (auto& l : out.ligaments) scalePath(l.path, fb, s, "ligament " + l.name);
  return out;
}

void scaleMuscleLengths(const model::Model& generic, const model::Model& scaled, model::ModelSpec& scaledSpec) {
  model::Data dg(generic), ds(scaled);
  realizeDefaultPose(generic, dg);
  realizeDefaultPose(scaled, ds);
  const auto ratio = [&](const model::GeometryPath& pg, const model::GeometryPath& ps) {
    muscle::calcPathState(generic, dg, pg, false, dg.pathState);
    muscle::calcPathState(scaled, ds, ps, false, ds.pathState);
    return dg.pathState.length > 0 ? ds.pathState.length / dg.pathState.length : 1.0;
  };
  // compile() keeps the spec's muscle and ligament order.
  for (size_t i = 0; i < scaled.muscles().size(); ++i) {
    const double k = ratio(generic.muscles()[i].path, scaled.muscles()[i].path);
    auto& p = scaledSpec.muscles[i].parameters;
    p.optimalFibreLength *= k;
    p.tendonSlackLength *= k;
  }
  for (size_t i = 0; i < scaled.ligaments().size(); ++i)
    scaledSpec.ligaments[i].slackLength *= ratio(generic.ligaments()[i].path, scaled.ligaments()[i].path);
}

MarkerTable averageMarkerFrames(const MarkerTable& markers, double start, double end, double maxMovement) {
  const auto [first, last] = frameRange(markers, start, end);
  MarkerTable out;
  out.markers = markers.markers;
  out.dataRate = markers.dataRate;
  out.units = markers.units;
  out.source = markers.source;
  out.time = {markers.time[static_cast<size_t>(first)]};
  out.xyz.setConstant(1, markers.xyz.cols(), std::nan(""));
  for (int c = 0; c < static_cast<int>(markers.markers.size()); ++c) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    int n = 0;
    for (Eigen::Index r = first; r <= last; ++r)
      if (markerPresent(markers, r, c)) {
        const Eigen::Vector3d p = markers.position(r, c);
        sum += p;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        ++n;
      }
    if (n == 0) continue;
    out.xyz.block<1, 3>(0, 3 * c) = (sum / n).transpose();
    if (maxMovement > 0 && (hi - lo).norm() > maxMovement)
      throw InputError(inputMessage(markers.source, "marker " + markers.markers[static_cast<size_t>(c)],
                                    fmt::format("movement within max_marker_movement {} m over {}–{} s (it moves {:.6g} m)", maxMovement,
                                                markers.time[static_cast<size_t>(first)], markers.time[static_cast<size_t>(last)],
                                                (hi - lo).norm())));
  }
  return out;
}

MarkerPlacement placeMarkers(const model::Model& scaled, const MarkerTable& staticPose, const IKTaskSet& tasks,
                             model::ModelSpec& scaledSpec) {
  const IKProblem problem = makeIKProblem(scaled, staticPose, &tasks);
  IKWorkspace ws(scaled, problem);
  model::Data data(scaled);
  realizeDefaultPose(scaled, data);
  MarkerPlacement out;
  out.status = solveIKFrame(scaled, data, problem, ws, staticPose, 0);
  calcMarkerPositions(scaled, data);
  out.errors = calcMarkerErrors(scaled, data, problem, staticPose, 0);
  out.q = data.q;
  placeMarkersAtPose(scaled, staticPose, out.q, scaledSpec, out);
  return out;
}

void placeMarkersAtPose(const model::Model& scaled, const MarkerTable& staticPose, const Eigen::VectorXd& q,
                        model::ModelSpec& scaledSpec, MarkerPlacement& out) {
  model::Data data(scaled);
  data.q = q;
  model::calcPositionKinematics(scaled, data);
  // Move each non-fixed marker to its experimental position, expressed in the marker's own frame.
  const model::FrameTable frames(scaled);
  std::vector<model::MarkerSpec> kept;
  for (const auto& m : scaledSpec.markers) {
    const int c = staticPose.marker(m.name);
    if (c < 0) {
      out.removed.push_back(m.name);
      continue;
    }
    model::MarkerSpec placed = m;
    if (!m.fixed && markerPresent(staticPose, 0, c)) {
      const model::Frame& f = frames.require(m.frame, "marker " + m.name);
      const SimTK::Transform X_GF = getBodyTransform(scaled, data, f.body) * f.X_BF;
      const Eigen::Vector3d p = staticPose.position(0, c);
      const SimTK::Vec3 p_F = ~X_GF * SimTK::Vec3(p[0], p[1], p[2]);
      placed.location = Vec3(p_F[0], p_F[1], p_F[2]);
      out.moved.push_back(m.name);
    }
    kept.push_back(std::move(placed));
  }
  scaledSpec.markers = std::move(kept);
}

ScaleResult runScaleTool(const model::ModelSpec& generic, const io::ScaleSettings& settings, const MarkerTable* scalerMarkers,
                         const MarkerTable* placerMarkers) {
  const model::CompileOptions options = model::CompileOptions::withoutContact();
  const auto genericModel = model::compile(generic, options);
  ScaleResult r;
  r.scales = calcBodyScales(*genericModel, settings, scalerMarkers);
  const bool scaling = settings.scalerApply;
  r.scaled = scaling ? scaleModelSpec(generic, r.scales, settings.preserveMassDistribution, settings.mass) : generic;
  auto scaledModel = model::compile(r.scaled, options);
  if (scaling) scaleMuscleLengths(*genericModel, *scaledModel, r.scaled);
  if (settings.placerApply) {
    if (!placerMarkers) throw InputError(inputMessage(settings.file, "MarkerPlacer", "a marker file for marker placement"));
    const MarkerTable pose =
        averageMarkerFrames(*placerMarkers, settings.placerTimeRange[0], settings.placerTimeRange[1], settings.maxMarkerMovement);
    r.placement = placeMarkers(*scaledModel, pose, settings.tasks, r.scaled);
  }
  for (const auto& b : generic.bodies) r.genericMass += b.mass;
  for (const auto& b : r.scaled.bodies) r.scaledMass += b.mass;
  return r;
}

}  // namespace myoknee::mechanics
