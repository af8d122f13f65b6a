#include "myoknee/model/contact_state.h"

namespace myoknee::model {

void ContactPairState::resize(int n) {
  hitTriangle.assign(n, -1);
  depth.assign(n, 0.0);
  pressure.assign(n, 0.0);
  energy.assign(n, 0.0);
  pressureSlope.assign(n, 0.0);
  depthGradient.assign(n, Vector6d::Zero());
}

}  // namespace myoknee::model
