#include "myoknee/mechanics/joint_mechanics.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/frame_pose.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/insert_compartments.h"
#include "myoknee/muscle/path.h"
#include "myoknee/tissue/blankevoort_ligament.h"
#include "myoknee/tissue/contact_compartments.h"
#include "myoknee/tissue/contact_stage.h"
#include "myoknee/units.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <iterator>
#include <string>

namespace myoknee::mechanics {

namespace {

/// Appends one summary's columns (labels on the first call) in JAM's order and names.
void summaryColumns(const std::string& base, const std::string& suffix, const tissue::ContactSummary& s,
                    std::vector<std::string>* labels, std::vector<double>& row) {
  auto scalar = [&](const char* name, double v) {
    if (labels) labels->push_back(base + name + suffix);
    row.push_back(v);
  };
  // A centre without pressure (or proximity) is undefined (NaN in the summary); the table holds
  // 0 there, as kUndefinedCentres says, since OpenSim's Storage reads no NaN.
  auto vec = [&](const char* name, const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) {
      if (labels) labels->push_back(base + name + suffix + "_" + "xyz"[k]);
      row.push_back(std::isfinite(v[k]) ? v[k] : 0.0);
    }
  };
  scalar("contact_area", s.contactArea);
  scalar("mean_proximity", s.meanProximity);
  scalar("max_proximity", s.maxProximity);
  vec("center_of_proximity", s.centerOfProximity);
  scalar("mean_pressure", s.meanPressure);
  scalar("max_pressure", s.maxPressure);
  vec("center_of_pressure", s.centerOfPressure);
  vec("contact_force", s.force);
  vec("contact_moment", s.moment);
}

/// One row of contact columns for every pair: total, regions 0..5, and for a pair casting from a
/// tibial insert its medial and lateral compartments (`compartments`: per pair, of its casting mesh).
void contactRow(const model::Model& model, const model::Data& data, const std::vector<model::InsertCompartments>& compartments,
                std::vector<std::string>* labels, std::vector<double>& row) {
  std::array<model::ContactSummary, 2> split;
  for (size_t k = 0; k < model.contacts().size(); ++k) {
    const model::Contact& c = model.contacts()[k];
    const model::ContactMesh& casting = model.contactMeshes()[static_cast<size_t>(c.castingMesh)].mesh;
    const std::string base = c.parameters.name + "." + casting.name;
    const tissue::ContactPairState& s = data.contacts[k];
    if (labels) labels->push_back(base + ".num_contacting_triangles");
    row.push_back(s.total.numContacting);
    summaryColumns(base + ".total.", "", s.total, labels, row);
    for (int r = 0; r < model::kNumContactRegions; ++r)
      summaryColumns(base + ".regional.", "_" + std::to_string(r), s.regional[static_cast<size_t>(r)], labels, row);
    if (!compartments[k].found) continue;
    tissue::calcCompartmentSummaries(casting, compartments[k], s, split);
    summaryColumns(base + ".medial.", "", split[0], labels, row);
    summaryColumns(base + ".lateral.", "", split[1], labels, row);
  }
}

std::string leaf(const std::string& name) { return name.substr(name.find_last_of('/') + 1); }

constexpr const char* kLigamentColumns[] = {"force_total", "force_spring", "force_damping", "length", "lengthening_speed", "strain"};

}  // namespace

FramePoseRequest parseFramePose(const model::FrameTable& frames, const std::string& childColonParent, const std::string& context) {
  const auto colon = childColonParent.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == childColonParent.size())
    throw InputError(inputMessage(context, childColonParent, "expected CHILD_FRAME:PARENT_FRAME, e.g. "
                                                             "/bodyset/tibia_r/tibia_implant:/bodyset/femur_r/femur_implant"));
  return {frames.require(childColonParent.substr(0, colon), context), frames.require(childColonParent.substr(colon + 1), context)};
}

JointMechanicsTables calcJointMechanics(const model::Model& model, const std::vector<double>& time, const Eigen::MatrixXd& q,
                                        const Eigen::MatrixXd& qdot, const JointMechanicsSettings& settings,
                                        const JointMechanicsFrameHook& hook) {
  JointMechanicsTables out;
  const Eigen::Index nf = q.rows();
  out.contact.name = "Contact forces";
  out.ligaments.name = "Ligament forces";
  out.contact.time = out.ligaments.time = time;
  for (const auto& l : model.ligaments())
    for (const char* m : kLigamentColumns) out.ligaments.labels.push_back(l.name + "." + m);
  out.ligaments.data.resize(nf, static_cast<Eigen::Index>(out.ligaments.labels.size()));
  out.framePoses.name = "Frame poses";
  out.framePoses.time = time;
  out.framePoses.inDegrees = true;
  for (const FramePoseRequest& p : settings.framePoses)
    for (const char* k : {"tx", "ty", "tz", "rx", "ry", "rz"})
      out.framePoses.labels.push_back(fmt::format("{}_in_{}.{}", leaf(p.child.name), leaf(p.parent.name), k));
  out.framePoses.data.resize(nf, static_cast<Eigen::Index>(out.framePoses.labels.size()));
  model::Data data(model);
  std::vector<double> row;
  // The compartments of each pair's casting mesh when it is a tibial insert (model/insert_compartments.h).
  std::vector<model::InsertCompartments> compartments;
  for (const auto& c : model.contacts()) compartments.push_back(model::tibialInsertCompartments(model, c.castingMesh));
  for (Eigen::Index f = 0; f < nf; ++f) {
    data.q = q.row(f).transpose();
    data.qdot = settings.ligamentDamping ? Eigen::VectorXd(qdot.row(f).transpose()) : Eigen::VectorXd::Zero(q.cols());
    calcVelocityKinematics(model, data);
    tissue::calcContacts(model, data);
    row.clear();
    contactRow(model, data, compartments, f == 0 ? &out.contact.labels : nullptr, row);
    if (f == 0) out.contact.data.resize(nf, static_cast<Eigen::Index>(out.contact.labels.size()));
    for (size_t c = 0; c < row.size(); ++c) out.contact.data(f, static_cast<Eigen::Index>(c)) = row[c];
    for (const auto& s : data.contacts) out.maxContactForce = std::max(out.maxContactForce, s.total.force.norm());
    // Ligaments at the pose and speed (damping as OpenSim's Blankevoort1991Ligament).
    for (size_t l = 0; l < model.ligaments().size(); ++l) {
      const model::Ligament& lig = model.ligaments()[l];
      muscle::calcPathState(model, data, lig.path, true, data.pathState);
      const auto lf = tissue::calcBlankevoortForce(lig.parameters, data.pathState.length, data.pathState.lengtheningSpeed);
      const Eigen::Index c0 = static_cast<Eigen::Index>(std::size(kLigamentColumns) * l);
      out.ligaments.data(f, c0) = lf.total;
      out.ligaments.data(f, c0 + 1) = lf.spring;
      out.ligaments.data(f, c0 + 2) = lf.damping;
      out.ligaments.data(f, c0 + 3) = data.pathState.length;
      out.ligaments.data(f, c0 + 4) = data.pathState.lengtheningSpeed;
      out.ligaments.data(f, c0 + 5) = lf.strain;
    }
    for (size_t p = 0; p < settings.framePoses.size(); ++p) {
      auto pose = poseTranslationAndXyzAngles(calcFramePose(model, data, settings.framePoses[p].child, settings.framePoses[p].parent));
      pose.tail<3>() *= kRadToDeg;
      out.framePoses.data.block<1, 6>(f, static_cast<Eigen::Index>(6 * p)) = pose.transpose();
    }
    if (hook) hook(static_cast<int>(f), data);
  }
  out.contact.comments = {"units: N, N·m, m, m², Pa; in each casting mesh frame, moments about its origin; regions "
                          "0..5 = −x, +x, −y, +y, −z, +z of the casting mesh frame; medial, lateral: a tibial insert's compartments "
                          "(split between its dwell points)",
                          kUndefinedCentres};
  out.framePoses.comments = {"units: m (tx, ty, tz: the child frame's origin in the parent frame, expressed in it), degrees (rx, ry, rz: "
                             "body-fixed x-y-z angles of the child's axes in the parent's, OpenSim's orientation convention)"};
  for (const FramePoseRequest& p : settings.framePoses)
    out.framePoses.comments.push_back(fmt::format("{} in {}", p.child.name, p.parent.name));
  return out;
}

Table tibiofemoralContact(const Table& contact, const std::vector<std::string>& pairs, const std::string& kneeJoint) {
  auto prefixOf = [&](const std::string& pair) {
    for (const auto& l : contact.labels) {
      const auto p = l.find(".total.contact_force_x");
      if (p != std::string::npos && l.rfind(pair + ".", 0) == 0) return l.substr(0, p);
    }
    throw InputError(inputMessage(contact.source, "", "the contact force '" + pair + "' of tibiofemoral_contact in the model"));
  };
  auto norm = [&](const std::string& column, Eigen::Index row) {
    double s = 0;
    for (const char* x : {"x", "y", "z"}) {
      const double v = contact.data(row, contact.requireColumn(column + x));
      s += v * v;
    }
    return std::sqrt(s);
  };
  Table c = makeTable("knee contact force (articular contact)", {"total", "medial", "lateral"}, contact.time);
  if (pairs.size() == 1) {
    const std::string p = prefixOf(pairs[0]);
    // The insert's own compartments when the table has them, else the mesh frame's z half-spaces.
    const bool split = contact.column(p + ".medial.contact_force_x") >= 0;
    const bool left = kneeJoint.size() > 2 && kneeJoint.compare(kneeJoint.size() - 2, 2, "_l") == 0;
    const std::string medial = split ? ".medial.contact_force_" : left ? ".regional.contact_force_5_" : ".regional.contact_force_4_";
    const std::string lateral = split ? ".lateral.contact_force_" : left ? ".regional.contact_force_4_" : ".regional.contact_force_5_";
    for (Eigen::Index f = 0; f < contact.rows(); ++f) {
      c.data(f, 0) = norm(p + ".total.contact_force_", f);
      c.data(f, 1) = norm(p + medial, f);
      c.data(f, 2) = norm(p + lateral, f);
    }
  } else {
    const std::string m = prefixOf(pairs.at(0)), l = prefixOf(pairs.at(1));
    for (Eigen::Index f = 0; f < contact.rows(); ++f) {
      c.data(f, 1) = norm(m + ".total.contact_force_", f);
      c.data(f, 2) = norm(l + ".total.contact_force_", f);
      c.data(f, 0) = c.data(f, 1) + c.data(f, 2);
    }
  }
  return c;
}

}  // namespace myoknee::mechanics
