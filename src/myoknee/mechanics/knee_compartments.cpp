#include "myoknee/mechanics/knee_compartments.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/model/model.h"

#include <fmt/format.h>

#include <utility>
#include <vector>

namespace myoknee::mechanics {

KneeContactForces calcKneeCompartmentForces(const SimTK::Vec3& force_T, const SimTK::Vec3& moment_T,
                                            const KneeCompartmentGeometry& g) {
  const double lateralSign = g.side == KneeSide::Right ? 1.0 : -1.0;
  const double zl = lateralSign * g.lateralDistance;
  const double zm = -lateralSign * g.medialDistance;
  KneeContactForces out;
  out.total = force_T.norm();
  out.compressive = -force_T[1];
  out.medial = (moment_T[0] - zl * out.compressive) / (zm - zl);
  out.lateral = out.compressive - out.medial;
  return out;
}

namespace {
bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

io::Table kneeContactTable(const Model& model, const JointReactionTrialResult& r, const KneeCompartmentGeometry& base,
                           double bodyWeight) {
  io::Table t;
  t.name = "Knee Contact Forces";
  t.time = r.loads.time;
  std::vector<std::pair<size_t, KneeCompartmentGeometry>> knees;
  for (size_t j = 0; j < r.joints.size(); ++j) {
    const std::string& child = model.body(r.joints[j].child).name;
    KneeCompartmentGeometry g = base;
    if (endsWith(child, "_l")) g.side = KneeSide::Left;
    else if (endsWith(child, "_r")) g.side = KneeSide::Right;
    else throw InputError(fmt::format("joint '{}': cannot tell the side of its child body '{}' (expected a name ending _l or _r)",
                                      r.joints[j].name, child));
    knees.emplace_back(j, g);
    for (const char* unit : {"", "_BW"})
      for (const char* c : {"F_total", "F_compressive", "F_medial", "F_lateral"})
        t.labels.push_back(fmt::format("{}_{}{}", r.joints[j].name, c, unit));
  }
  t.data.resize(r.loads.rows(), static_cast<Eigen::Index>(t.labels.size()));
  for (Eigen::Index f = 0; f < r.loads.rows(); ++f)
    for (size_t k = 0; k < knees.size(); ++k) {
      const Eigen::Index base9 = static_cast<Eigen::Index>(9 * knees[k].first);
      const SimTK::Vec3 force(r.loads.data(f, base9), r.loads.data(f, base9 + 1), r.loads.data(f, base9 + 2));
      const SimTK::Vec3 moment(r.loads.data(f, base9 + 3), r.loads.data(f, base9 + 4), r.loads.data(f, base9 + 5));
      const auto c = calcKneeCompartmentForces(force, moment, knees[k].second);
      const double v[4] = {c.total, c.compressive, c.medial, c.lateral};
      for (int i = 0; i < 4; ++i) {
        t.data(f, static_cast<Eigen::Index>(8 * k + i)) = v[i];
        t.data(f, static_cast<Eigen::Index>(8 * k + 4 + i)) = v[i] / bodyWeight;
      }
    }
  return t;
}

}  // namespace myoknee::mechanics
