// Internal to tissue/: the running sums of a region's contact resultants (articular_contact.cpp,
// contact_compartments.cpp). Not installed.
#pragma once

#include "myoknee/model/contact_state.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace myoknee::tissue::detail {

using model::ContactSummary;

/// Running sums of one region; finish() turns them into a ContactSummary.
struct Accumulator {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  Eigen::Vector3d pc = Eigen::Vector3d::Zero(), dc = Eigen::Vector3d::Zero();
  double pA = 0, dA = 0, area = 0, sumD = 0, sumP = 0, maxD = 0, maxP = 0, energy = 0;
  int n = 0;

  void add(const Eigen::Vector3d& c, const Eigen::Vector3d& f, double d, double p, double A, double U) {
    force += f;
    moment += c.cross(f);
    pc += p * A * c;
    dc += d * A * c;
    pA += p * A;
    dA += d * A;
    area += A;
    sumD += d;
    sumP += p;
    maxD = std::max(maxD, d);
    maxP = std::max(maxP, p);
    energy += U;
    ++n;
  }

  void finish(ContactSummary& s) const {
    s.force = force;
    s.moment = moment;
    const double nan = std::nan("");
    s.centerOfPressure = pA > 0 ? Eigen::Vector3d(pc / pA) : Eigen::Vector3d::Constant(nan);
    s.centerOfProximity = dA > 0 ? Eigen::Vector3d(dc / dA) : Eigen::Vector3d::Constant(nan);
    s.contactArea = area;
    s.meanProximity = n ? sumD / n : 0;
    s.meanPressure = n ? sumP / n : 0;
    s.maxProximity = maxD;
    s.maxPressure = maxP;
    s.energy = energy;
    s.numContacting = n;
  }
};

}  // namespace myoknee::tissue::detail
