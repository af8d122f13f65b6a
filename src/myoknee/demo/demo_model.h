// The embedded demo: a small right-leg model written in code and a synthetic trial for it,
// so that `myoknee demo` runs the whole pipeline with nothing from outside the project.
#pragma once

#include "myoknee/io/emg_map.h"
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

/// Adds ten Millard2012 muscles used with a rigid tendon (glmax, iliopsoas, recfem, vaslat,
/// vasmed, bflh, semimem, gasmed, soleus, tibant; Arnold et al. 2010 strengths, fibre lengths and
/// pennation; straight paths through via points spanning hip, knee and ankle; tendon slack
/// lengths that put each fibre at its optimal length in the trial's middle posture, hip 10°
/// flexion, knee 32° flexion, ankle 2° plantarflexion) and reserve CoordinateActuators on every
/// coordinate (strong pelvis residuals, 1 N·m flexion reserves).
void addDemoMuscles(model::ModelSpec& spec);

/// Synthetic EMG for eight of the demo muscles: envelopes shaped like normal walking EMG.
struct DemoEmg {
  io::Table envelopes;  ///< one column per channel (VL, VM, RF, BF, MH, GM, SOL, TA), 0…1
  io::EmgMap map;       ///< channel → muscle
};

/// The envelopes at `time`, the cycle running from its first to its last value.
DemoEmg makeDemoEmg(const std::vector<double>& time);

/// A synthetic walking-like trial for the demo model: hip, knee and ankle flexion follow normal
/// gait (smooth periodic fits to its key points; heel strike at 0, toe-off at 60 % of the cycle),
/// the pelvis tilted forward 10°, and a ground reaction force on the foot in the first 60 %.
struct DemoTrial {
  io::Table coordinates;   ///< the true coordinates, OpenSim .mot style (inDegrees = yes)
  io::MarkerTable markers; ///< markers from the true kinematics plus 1 mm deterministic noise
  io::ExternalLoads loads; ///< one ground reaction force on foot_r, expressed in ground
};

/// Generates `duration` seconds at `rate` Hz.
DemoTrial makeDemoTrial(const model::Model& model, double duration = 1.0, double rate = 100.0);

}  // namespace myoknee::demo
