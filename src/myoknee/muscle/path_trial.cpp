#include "myoknee/muscle/path_trial.h"

#include "myoknee/mechanics/kinematics.h"
#include "myoknee/muscle/path.h"

#include <algorithm>

namespace myoknee::muscle {

MusclePathTrial calcMusclePathTrial(const model::Model& model, model::Data& data, const Eigen::MatrixXd& Q,
                                    const Eigen::MatrixXd& Qdot, bool coupled) {
  const Eigen::Index nf = Q.rows();
  const int nm = static_cast<int>(model.muscles().size());
  const int nc = model.numCoordinates();
  const bool withSpeed = Qdot.size() > 0;
  MusclePathTrial out;
  out.length.setZero(nf, nm);
  out.lengtheningSpeed.setZero(nf, nm);

  // Spanned coordinates (for a coupled model also the independent coordinates of spanned dependents).
  std::vector<char> spanned(nc, 0);
  for (const auto& m : model.muscles())
    for (auto c : spannedCoordinates(model, m.path)) spanned[c.value] = 1;
  if (coupled)
    for (const auto& cp : model.couplers())
      if (spanned[cp.dependent.value]) spanned[cp.independent.value] = 1;
  std::vector<int> column(nc, -1);
  for (int c = 0; c < nc; ++c)
    if (spanned[c]) {
      column[c] = static_cast<int>(out.coordinates.size());
      out.coordinates.push_back(model::CoordinateId{c});
      out.momentArm.push_back(Eigen::MatrixXd::Zero(nf, nm));
    }
  out.coordinateColumn = column;

  Eigen::VectorXd r(nc);
  for (Eigen::Index f = 0; f < nf; ++f) {
    data.q = Q.row(f).transpose();
    mechanics::applyCouplers(model, data.q);
    if (withSpeed) {
      data.qdot = Qdot.row(f).transpose();
      for (const auto& cp : model.couplers())
        data.qdot[cp.dependent.value] = cp.scale * cp.function->calc(data.q[cp.independent.value], 1) * data.qdot[cp.independent.value];
      mechanics::calcVelocityKinematics(model, data);
    } else {
      mechanics::calcPositionKinematics(model, data);
    }
    bool anyWrap = false;
    for (int m = 0; m < nm; ++m) {
      const GeometryPath& path = model.muscles()[m].path;
      calcPathState(model, data, path, withSpeed, data.pathState);
      out.length(f, m) = data.pathState.length;
      out.lengtheningSpeed(f, m) = data.pathState.lengtheningSpeed;
      anyWrap |= std::any_of(data.pathState.wrapped.begin(), data.pathState.wrapped.end(), [](char w) { return w != 0; });
      calcMomentArms(model, data, path, data.pathState, r);
      if (coupled)
        for (const auto& cp : model.couplers())
          r[cp.independent.value] += r[cp.dependent.value] * cp.scale * cp.function->calc(data.q[cp.independent.value], 1);
      for (int c = 0; c < nc; ++c)
        if (column[c] >= 0) out.momentArm[column[c]](f, m) = r[c];
    }
    out.framesWithWrap += anyWrap;
  }
  return out;
}

}  // namespace myoknee::muscle
