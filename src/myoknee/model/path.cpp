#include "myoknee/model/path.h"

#include <cctype>

namespace myoknee::model {

bool parseQuadrant(const std::string& text, Quadrant& out) {
  std::string s;
  for (char c : text) if (!std::isspace(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "all" || s.empty()) { out = Quadrant{}; return true; }
  int sign = 1;
  if (s[0] == '+' || s[0] == '-') { sign = s[0] == '-' ? -1 : 1; s = s.substr(1); }
  if (s.size() != 1 || s[0] < 'x' || s[0] > 'z') return false;
  out = Quadrant{s[0] - 'x', sign};
  return true;
}

bool parseEllipsoidMethod(const std::string& text, EllipsoidMethod& out) {
  std::string s;
  for (char ch : text) s += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (s.empty() || s == "hybrid") out = EllipsoidMethod::Hybrid;
  else if (s == "midpoint") out = EllipsoidMethod::Midpoint;
  else if (s == "axial") out = EllipsoidMethod::Axial;
  else return false;
  return true;
}

void PathState::reserve(const GeometryPath& path) {
  nodes.reserve(path.points.size() + 2 * path.wraps.size());
  wrapped.assign(path.wraps.size(), 0);
}

}  // namespace myoknee::model
