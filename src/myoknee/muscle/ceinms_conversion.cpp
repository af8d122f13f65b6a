#include "myoknee/muscle/ceinms_conversion.h"

namespace myoknee::muscle {

CeinmsMtuParameters ceinmsParametersFromOsim(const model::Muscle& m) {
  CeinmsMtuParameters p{m.parameters};
  p.strengthCoefficient = 1;
  p.damping = 0.1;
  p.percentageChange = 0.15;
  return p;
}

}  // namespace myoknee::muscle
