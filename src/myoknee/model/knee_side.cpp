// The side of a model's knee (knee_side.h).
#include "myoknee/model/knee_side.h"

#include "myoknee/error.h"
#include "myoknee/model/model.h"
#include "myoknee/model/spec.h"

#include <fmt/format.h>

#include <cctype>
#include <set>

namespace myoknee::model {

namespace {

bool endsWith(const std::string& s, const char* tail) {
  const std::string t(tail);
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

/// The 12-DoF side of a coordinate list (name, joint, free); `where` names the model.
template <class Each>
std::optional<KneeSide> twelveDofSide(Each each, const std::string& file, const std::string& modelName) {
  bool found[2] = {false, false};
  each([&](const std::string& name, const std::string& joint, bool free) {
    for (KneeSide s : {KneeSide::Left, KneeSide::Right})
      if (free && joint == onSide("knee", s) && name != onSide("knee_flex", s)) found[s == KneeSide::Right ? 1 : 0] = true;
  });
  if (found[0] && found[1])
    throw InputError(inputMessage(file, "JointSet",
                                  fmt::format("one 12-DoF knee (model '{}' has free secondary coordinates in both knee_l and knee_r): "
                                              "give the side (--side)", modelName)));
  if (found[1]) return KneeSide::Right;
  if (found[0]) return KneeSide::Left;
  return std::nullopt;
}

}  // namespace

const char* sideSuffix(KneeSide side) { return side == KneeSide::Left ? "l" : "r"; }

const char* sideWord(KneeSide side) { return side == KneeSide::Left ? "left" : "right"; }

std::string onSide(const std::string& base, KneeSide side) { return base + "_" + sideSuffix(side); }

KneeSide parseKneeSide(const std::string& text, const std::string& where) {
  std::string s;
  for (char c : text) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "l" || s == "left") return KneeSide::Left;
  if (s == "r" || s == "right") return KneeSide::Right;
  throw InputError(inputMessage(where, text, "left or right (l or r)"));
}

std::optional<KneeSide> sideOfName(const std::string& name) {
  if (endsWith(name, "_l")) return KneeSide::Left;
  if (endsWith(name, "_r")) return KneeSide::Right;
  return std::nullopt;
}

bool isKneeSecondaryCoordinate(const Coordinate& c, KneeSide side) {
  return (c.joint == onSide("knee", side) || c.joint == onSide("pf", side)) && c.name != onSide("knee_flex", side);
}

std::optional<KneeSide> findTwelveDofKneeSide(const Model& model) {
  return twelveDofSide(
      [&](auto f) {
        for (const Coordinate& c : model.coordinates()) f(c.name, c.joint, !c.locked && !c.dependent);
      },
      model.spec().file, model.name());
}

std::optional<KneeSide> findTwelveDofKneeSide(const ModelSpec& spec) {
  std::set<std::string> dependent;
  for (const auto& k : spec.couplers) dependent.insert(k.dependentCoordinate);
  return twelveDofSide(
      [&](auto f) {
        for (const CoordinateSpec& c : spec.coordinates) f(c.name, c.joint, !c.locked && !dependent.count(c.name));
      },
      spec.file, spec.name);
}

KneeSide twelveDofKneeSide(const Model& model) {
  if (const auto s = findTwelveDofKneeSide(model)) return *s;
  throw InputError(inputMessage(model.spec().file, "JointSet",
                                fmt::format("a 12-DoF knee, whose secondary knee coordinates are free coordinates of joints knee_r and pf_r, or knee_l and pf_l, besides "
                                            "knee_flex (model '{}' has none)", model.name())));
}

KneeSide resolveKneeSide(const Model& model, const std::string& flag) {
  return flag.empty() ? twelveDofKneeSide(model) : parseKneeSide(flag);
}

std::vector<std::string> comakDefaultPrimary(KneeSide side) {
  std::vector<std::string> out;
  for (const char* base : {"hip_flex", "hip_add", "hip_rot", "knee_flex", "ankle_flex"}) out.push_back(onSide(base, side));
  return out;
}

}  // namespace myoknee::model
