// External loads (ground reaction forces) resolved against a Model and evaluated in time as
// OpenSim's ExternalForce does.
#pragma once

#include "myoknee/io/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/model/gcv_spline.h"

#include <array>
#include <vector>

namespace myoknee::mechanics {

/// The ExternalForces of an ExternalLoads file, bound to a model. Each data column is a
/// function of time exactly as OpenSim's ExternalForce builds it: a cubic interpolating
/// GCVSpline through the samples when there are more than 3 rows (piecewise linear for 2–3
/// rows, constant for 1). Forces and torques are re-expressed in ground, points in the
/// applied-to body.
class ExternalLoadSet {
 public:
  /// Throws InputError naming the .xml and the ExternalForce when a body does not exist in the
  /// model.
  ExternalLoadSet(const Model& model, const io::ExternalLoads& loads);

  /// Number of enabled forces (the size of the vector calcLoads fills).
  int size() const { return static_cast<int>(forces_.size()); }
  double startTime() const { return t0_; }
  double endTime() const { return t1_; }
  const std::string& file() const { return file_; }

  /// The loads at time t. Uses the pose of the bodies that forces or points are expressed in,
  /// so data.state must be realized to Position at the same coordinates. Writes `out`
  /// (resized once to size(); no allocation afterwards).
  void calcLoads(const Model& model, const Data& data, double t, std::vector<BodyLoad>& out) const;

 private:
  /// A time series of one data column with OpenSim's interpolation.
  struct Channel {
    model::GCVSpline spline;     // used when the table has more than 3 rows
    std::vector<double> t, v;     // piecewise-linear / constant cases
    double calc(double time) const;
  };
  struct Force {
    model::BodyId appliedTo, forceFrame, pointFrame;
    bool hasPoint = false, hasTorque = false;
    std::array<Channel, 3> force, point, torque;
  };
  std::vector<Force> forces_;
  double t0_ = 0, t1_ = 0;
  std::string file_;
};

}  // namespace myoknee::mechanics
