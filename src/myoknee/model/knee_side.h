// The side of a model's knee (issue 26 item 3): resolved once, from the model's 12-DoF knee or a
// flag, and the names OpenSim JAM's knees carry on that side (joints knee_<s> and pf_<s>, knee
// flexion knee_flex_<s>, COMAK's primary hip_flex_<s> …). Passive flexion, COMAK IK, COMAK, the
// EMG-assisted solver, joint mechanics, the calibration loop and the study take their side from
// here instead of right-knee defaults.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace myoknee::model {

class Model;
struct ModelSpec;
struct Coordinate;

enum class KneeSide { Left, Right };

/// "l" or "r", the suffix of the side's names.
const char* sideSuffix(KneeSide side);

/// "left" or "right".
const char* sideWord(KneeSide side);

/// `base` on the side: base + "_" + suffix ("knee_flex", Left → "knee_flex_l").
std::string onSide(const std::string& base, KneeSide side);

/// A flag's side: l, left, r, right (any case). Throws InputError naming `where` and `text` otherwise.
KneeSide parseKneeSide(const std::string& text, const std::string& where = "--side");

/// The side a name ends on ("_l" / "_r", e.g. a joint walker_knee_l or a body tibia_r); none otherwise.
std::optional<KneeSide> sideOfName(const std::string& name);

/// Whether coordinate `c` is a secondary coordinate of a 12-DoF knee on `side`: of joint
/// knee_<s> or pf_<s>, other than knee_flex_<s> (locked or not).
bool isKneeSecondaryCoordinate(const Coordinate& c, KneeSide side);

/// The side of the model's 12-DoF knee: the side whose joint knee_<s> has a free (neither locked
/// nor coupler-dependent) coordinate other than knee_flex_<s>. None when neither has; throws
/// InputError naming the model when both have (ambiguous: give the side).
std::optional<KneeSide> findTwelveDofKneeSide(const Model& model);
/// The same on a spec (before compiling; a coupler's dependent coordinate is not free).
std::optional<KneeSide> findTwelveDofKneeSide(const ModelSpec& spec);

/// findTwelveDofKneeSide, or InputError naming the model ("a 12-DoF knee: joints knee_r and pf_r,
/// or knee_l and pf_l").
KneeSide twelveDofKneeSide(const Model& model);

/// `flag` when it is given (parseKneeSide), else the model's 12-DoF knee (twelveDofKneeSide).
KneeSide resolveKneeSide(const Model& model, const std::string& flag);

/// COMAK's default primary coordinates on a side (OpenSim JAM's names): hip_flex, hip_add,
/// hip_rot, knee_flex, ankle_flex.
std::vector<std::string> comakDefaultPrimary(KneeSide side);

}  // namespace myoknee::model
