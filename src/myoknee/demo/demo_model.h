// The embedded demo: a small right-leg model written in code and a synthetic trial for it,
// so that `myoknee demo` runs the whole pipeline with nothing from outside the project.
#pragma once

#include "myoknee/io/external_loads.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/model/model.h"
#include "myoknee/model/spec.h"

namespace myoknee::demo {

/// Pelvis (6-DoF CustomJoint to ground), femur (3-DoF hip), tibia (1-DoF knee CustomJoint
/// whose tibial translation follows flexion), foot (ankle PinJoint); 15 markers; OpenSim
/// coordinate names (pelvis_tilt … ankle_angle_r). Masses and lengths of a 75 kg adult leg.
model::ModelSpec makeDemoLegSpec();

/// A synthetic walking-like trial for the demo model.
struct DemoTrial {
  io::Table coordinates;   ///< the true coordinates, OpenSim .mot style (inDegrees = yes)
  io::MarkerTable markers; ///< markers from the true kinematics plus 1 mm deterministic noise
  io::ExternalLoads loads; ///< one ground reaction force on foot_r, expressed in ground
};

/// Generates `duration` seconds at `rate` Hz.
DemoTrial makeDemoTrial(const model::Model& model, double duration = 1.0, double rate = 100.0);

}  // namespace myoknee::demo
