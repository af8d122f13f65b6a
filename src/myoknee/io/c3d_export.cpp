// C3D → MarkerTable / GRF Table / analog Table (see c3d_export.h).
#include "myoknee/io/c3d_export.h"

#include "myoknee/error.h"

#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace myoknee::io {

Eigen::Matrix3d parseAxisRotation(const std::string& spec) {
  if (spec.empty() || spec == "none") return Eigen::Matrix3d::Identity();
  const std::string s = spec == "yup" ? "x,z,-y" : spec;
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  std::stringstream in(s);
  std::string item;
  int row = 0;
  while (std::getline(in, item, ',')) {
    if (row > 2) break;
    double sign = 1;
    if (!item.empty() && (item[0] == '-' || item[0] == '+')) sign = item[0] == '-' ? -1 : 1, item = item.substr(1);
    if (item.size() != 1 || (item[0] != 'x' && item[0] != 'y' && item[0] != 'z' && item[0] != 'X' && item[0] != 'Y' && item[0] != 'Z'))
      throw InputError(inputMessage("", "--rotate " + spec, "expected none, yup or three signed axes such as x,z,-y"));
    R(row++, std::tolower(static_cast<unsigned char>(item[0])) - 'x') = sign;
  }
  if (row != 3 || std::getline(in, item, ',') || std::abs(R.determinant() - 1.0) > 1e-12)
    throw InputError(inputMessage("", "--rotate " + spec, "three signed axes forming a right-handed frame expected (e.g. x,z,-y)"));
  return R;
}

double c3dUnitsToMetres(const C3dFile& f) {
  if (f.pointUnits.empty() || f.pointUnits == "mm") return 1e-3;
  if (f.pointUnits == "cm") return 1e-2;
  if (f.pointUnits == "m") return 1.0;
  throw InputError(inputMessage(f.source, "POINT:UNITS", "mm, cm or m expected, found '" + f.pointUnits + "'"));
}

MarkerTable c3dMarkerTable(const C3dFile& f, const Eigen::Matrix3d& R_OL) {
  MarkerTable m;
  m.markers = f.pointLabels;
  m.dataRate = f.pointRate;
  m.units = "m";
  m.source = f.source;
  m.origDataStartFrame = f.firstFrame;
  const double k = c3dUnitsToMetres(f);
  const Eigen::Index n = f.points.rows();
  const int nm = static_cast<int>(f.pointLabels.size());
  m.time.resize(n);
  m.xyz.resize(n, 3 * nm);
  for (Eigen::Index r = 0; r < n; ++r) {
    m.time[r] = static_cast<double>(r) / f.pointRate;
    for (int i = 0; i < nm; ++i)
      m.xyz.block<1, 3>(r, 3 * i) = (R_OL * (k * f.points.block<1, 3>(r, 3 * i).transpose())).transpose();
  }
  return m;
}

Table c3dGrfTable(const C3dFile& f, const std::vector<ForcePlateLoads>& plates, const Eigen::Matrix3d& R_OL) {
  Table t;
  t.name = "ground reaction forces from " + f.source;
  const double k = c3dUnitsToMetres(f);
  const Eigen::Index n = f.analog.rows();
  const int np = static_cast<int>(plates.size());
  for (int p = 1; p <= np; ++p) {
    for (const char* c : {"vx", "vy", "vz"}) t.labels.push_back(fmt::format("{}_ground_force_{}", p, c));
    for (const char* c : {"px", "py", "pz"}) t.labels.push_back(fmt::format("{}_ground_force_{}", p, c));
  }
  for (int p = 1; p <= np; ++p)
    for (const char* c : {"x", "y", "z"}) t.labels.push_back(fmt::format("{}_ground_torque_{}", p, c));
  t.time.resize(n);
  t.data.resize(n, 9 * np);
  for (Eigen::Index s = 0; s < n; ++s) {
    t.time[s] = static_cast<double>(s) / f.analogRate;
    for (int p = 0; p < np; ++p) {
      const ForcePlateLoads& L = plates[p];
      t.data.block<1, 3>(s, 6 * p) = (R_OL * L.force.row(s).transpose()).transpose();
      t.data.block<1, 3>(s, 6 * p + 3) = (R_OL * (k * L.cop.row(s).transpose())).transpose();
      t.data.block<1, 3>(s, 6 * np + 3 * p) = (R_OL * (k * L.freeMoment.row(s).transpose())).transpose();
    }
  }
  t.comments.push_back("forces N (reaction on the subject), centre of pressure m, free moment about the COP N·m");
  return t;
}

Table c3dAnalogTable(const C3dFile& f, const std::vector<std::string>& labels) {
  std::vector<int> cols;
  if (labels.empty()) {
    for (int c = 0; c < static_cast<int>(f.analogLabels.size()); ++c) cols.push_back(c);
  } else {
    for (const auto& l : labels) {
      const int c = f.analogIndex(l);
      if (c < 0) throw InputError(inputMessage(f.source, "ANALOG:LABELS", fmt::format("no analog channel '{}'", l)));
      cols.push_back(c);
    }
  }
  Table t;
  t.name = "analog channels from " + f.source;
  const Eigen::Index n = f.analog.rows();
  t.time.resize(n);
  t.data.resize(n, static_cast<Eigen::Index>(cols.size()));
  // Column labels without blanks (OpenSim's Storage splits labels on them: "load cell" →
  // "load_cell"); a label that becomes another's takes its channel number.
  std::vector<std::string> renamed;
  for (std::size_t j = 0; j < cols.size(); ++j) {
    const std::string& original = f.analogLabels[cols[j]];
    std::string label = original;
    for (char& c : label)
      if (std::isspace(static_cast<unsigned char>(c))) c = '_';
    if (label.empty()) label = "channel";
    if (std::find(t.labels.begin(), t.labels.end(), label) != t.labels.end()) label += "_" + std::to_string(cols[j] + 1);
    if (label != original) renamed.push_back(fmt::format("'{}' as {}", original, label));
    t.labels.push_back(label);
    t.data.col(static_cast<Eigen::Index>(j)) = f.analog.col(cols[j]);
  }
  for (Eigen::Index s = 0; s < n; ++s) t.time[s] = static_cast<double>(s) / f.analogRate;
  std::string units;
  for (int c : cols) units += (units.empty() ? "" : " ") + (f.analogUnits[c].empty() ? std::string("?") : f.analogUnits[c]);
  t.comments.push_back("units (ANALOG:UNITS, per column): " + units);
  if (!renamed.empty()) {
    std::string list;
    for (const auto& r : renamed) list += (list.empty() ? "" : ", ") + r;
    t.comments.push_back("channels renamed without blanks: " + list);
  }
  return t;
}

std::vector<std::string> footMarkers(const C3dFile& file, char side) {
  std::vector<std::string> out;
  for (const auto& label : file.pointLabels) {
    if (label.size() < 3 || std::toupper(static_cast<unsigned char>(label[0])) != std::toupper(static_cast<unsigned char>(side))) continue;
    // A side prefix: L/R then a separator or a capital (LHeel, L_TOE, l.mt5), not a word (Lumbar).
    const char next = label[1];
    if (!(next == '_' || next == '.' || next == '-' || std::isupper(static_cast<unsigned char>(next)))) continue;
    std::string lower;
    for (char c : label.substr(1)) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* part : {"heel", "hee", "toe", "foot", "mt", "met", "cal", "hallux"})
      if (lower.find(part) != std::string::npos) {
        out.push_back(label);
        break;
      }
  }
  return out;
}

std::vector<PlateFootAssignment> assignPlatesToFeet(const C3dFile& file, const std::vector<ForcePlateLoads>& plates, double threshold) {
  const double toMetres = c3dUnitsToMetres(file);
  const std::vector<std::string> left = footMarkers(file, 'L'), right = footMarkers(file, 'R');
  auto indices = [&](const std::vector<std::string>& names) {
    std::vector<int> idx;
    for (const auto& n : names) idx.push_back(static_cast<int>(std::find(file.pointLabels.begin(), file.pointLabels.end(), n) - file.pointLabels.begin()));
    return idx;
  };
  const std::vector<int> li = indices(left), ri = indices(right);
  // The centroid of a foot's markers at frame f (lab, m); false when none is valid.
  auto centroid = [&](const std::vector<int>& idx, Eigen::Index f, Eigen::Vector3d& c) {
    c.setZero();
    int n = 0;
    for (int m : idx) {
      const Eigen::Vector3d p = file.points.block<1, 3>(f, 3 * m).transpose();
      if (p.allFinite()) c += p, ++n;
    }
    if (n == 0) return false;
    c *= toMetres / n;
    return true;
  };
  std::vector<PlateFootAssignment> out;
  for (size_t k = 0; k < plates.size(); ++k) {
    const ForcePlateLoads& pl = plates[k];
    PlateFootAssignment a;
    a.plate = static_cast<int>(k) + 1;
    if (left.empty() || right.empty()) {
      a.note = "no foot markers of both sides (labels L…/R… naming heel, toe, foot, mt, cal)";
      out.push_back(a);
      continue;
    }
    const Eigen::Vector3d normal = pl.R_LP.col(2);
    int nearLeft = 0, nearRight = 0;
    std::vector<double> dLeft, dRight;
    for (Eigen::Index f = 0; f < file.points.rows(); ++f) {
      const Eigen::Index sample = f * std::max(1, file.analogPerFrame);
      if (sample >= pl.force.rows() || !(pl.force.row(sample).norm() > threshold) || !pl.cop.row(sample).allFinite()) continue;
      Eigen::Vector3d cl, cr;
      if (!centroid(li, f, cl) || !centroid(ri, f, cr)) continue;
      const Eigen::Vector3d cop = pl.cop.row(sample).transpose() * toMetres;
      auto inPlane = [&](const Eigen::Vector3d& c) {
        const Eigen::Vector3d d = c - cop;
        return (d - d.dot(normal) * normal).norm();
      };
      const double l = inPlane(cl), r = inPlane(cr);
      ++a.loadedFrames;
      if (l < r) ++nearLeft, dLeft.push_back(l);
      else ++nearRight, dRight.push_back(r);
    }
    if (a.loadedFrames == 0) {
      a.note = fmt::format("never above {} N with both feet's markers visible", threshold);
      out.push_back(a);
      continue;
    }
    const bool isLeft = nearLeft >= nearRight;
    a.side = isLeft ? "left" : "right";
    a.framesNearerOther = isLeft ? nearRight : nearLeft;
    std::vector<double>& d = isLeft ? dLeft : dRight;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    a.medianDistance = d[d.size() / 2];
    if (a.framesNearerOther > a.loadedFrames / 5)
      a.note = fmt::format("both feet: {} of {} loaded frames nearer the other foot; assigned to the {} foot for most of them", a.framesNearerOther,
                           a.loadedFrames, a.side);
    else if (a.medianDistance > 0.25)
      a.note = fmt::format("the COP lies {:.2f} m (median) from the {} foot's markers", a.medianDistance, a.side);
    out.push_back(a);
  }
  return out;
}

ExternalLoads externalLoadsForPlates(const std::vector<PlateFootAssignment>& plates, const std::string& leftBody,
                                     const std::string& rightBody) {
  ExternalLoads e;
  e.name = "ExternalLoads";
  e.version = 40000;
  for (const auto& p : plates) {
    ExternalForceSpec f;
    f.name = fmt::format("FP{}", p.plate);
    f.appliedToBody = p.side == "left" ? leftBody : p.side == "right" ? rightBody : "ground";
    f.enabled = !p.side.empty();
    f.forceIdentifier = fmt::format("{}_ground_force_v", p.plate);
    f.pointIdentifier = fmt::format("{}_ground_force_p", p.plate);
    f.torqueIdentifier = fmt::format("{}_ground_torque_", p.plate);
    e.forces.push_back(f);
  }
  return e;
}

std::pair<int, std::string> parsePlateFoot(const std::string& text, const std::string& where) {
  const auto eq = text.find('=');
  const std::string side = eq == std::string::npos ? "" : text.substr(eq + 1);
  int plate = 0;
  if (eq != std::string::npos && eq > 0 && text.find_first_not_of("0123456789") == eq && eq < 9) plate = std::stoi(text.substr(0, eq));
  if (plate < 1 || (side != "left" && side != "right" && side != "none"))
    throw InputError(fmt::format("{} '{}': expected N=left, N=right or N=none (N the plate, from 1)", where, text));
  return {plate, side};
}

}  // namespace myoknee::io
