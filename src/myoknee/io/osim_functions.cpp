// OpenSim Function elements (Constant, LinearFunction, SimmSpline, PiecewiseLinearFunction,
// PolynomialFunction, GCVSpline, MultiplierFunction) into model::FunctionSpec.
#include "myoknee/io/osim_xml.h"

#include <array>
#include <cstring>

namespace myoknee::io::detail {

using model::FunctionSpec;

namespace {

constexpr std::array<const char*, 7> kFunctionTypes = {
    "Constant", "LinearFunction", "SimmSpline", "PiecewiseLinearFunction",
    "PolynomialFunction", "GCVSpline", "MultiplierFunction"};

std::string functionTypeList() {
  std::string s;
  for (const char* t : kFunctionTypes) s += (s.empty() ? "" : ", ") + std::string(t);
  return s;
}

// Reads the x/y knots of a spline or piecewise-linear function and checks them.
void readKnots(const XmlFile& f, pugi::xml_node el, FunctionSpec& fn, std::size_t minKnots) {
  const pugi::xml_node xs = el.child("x"), ys = el.child("y");
  if (!xs || !ys) fail(f, el, "expected <x> and <y> knot lists");
  fn.x = numbers(f, xs);
  fn.y = numbers(f, ys);
  if (fn.x.size() != fn.y.size())
    fail(f, el, "x has " + std::to_string(fn.x.size()) + " values but y has " + std::to_string(fn.y.size()));
  if (fn.x.size() < minKnots) fail(f, el, "expected at least " + std::to_string(minKnots) + " knots");
  for (std::size_t i = 1; i < fn.x.size(); ++i)
    if (!(fn.x[i] > fn.x[i - 1])) fail(f, xs, "x values must be strictly increasing");
}

}  // namespace

bool isFunctionType(const std::string& type) {
  for (const char* t : kFunctionTypes)
    if (type == t) return true;
  return false;
}

pugi::xml_node findFunction(pugi::xml_node owner, const char* property) {
  for (pugi::xml_node c = owner.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element) continue;
    // OpenSim 3: <property><FunctionType>...</FunctionType></property> (empty = none).
    if (std::strcmp(c.name(), property) == 0 && !c.attribute("name")) {
      for (pugi::xml_node g = c.first_child(); g; g = g.next_sibling())
        if (g.type() == pugi::node_element) return g;
      return {};
    }
    // OpenSim 4: <FunctionType name="property">...</FunctionType>.
    if (std::strcmp(c.attribute("name").value(), property) == 0) return c;
  }
  return {};
}

FunctionSpec parseFunction(const XmlFile& f, pugi::xml_node el) {
  const std::string type = el.name();
  FunctionSpec fn;
  if (type == "Constant") {
    fn.kind = FunctionSpec::Kind::Constant;
    fn.value = childNumber(f, el, "value", 0.0);
  } else if (type == "LinearFunction") {
    fn.kind = FunctionSpec::Kind::Linear;
    const pugi::xml_node c = el.child("coefficients");
    fn.coefficients = c ? numbers(f, c) : std::vector<double>{1.0, 0.0};
    if (fn.coefficients.size() != 2) fail(f, el, "LinearFunction needs 2 coefficients (slope intercept)");
  } else if (type == "PolynomialFunction") {
    fn.kind = FunctionSpec::Kind::Polynomial;
    const pugi::xml_node c = el.child("coefficients");
    if (c) fn.coefficients = numbers(f, c);
    if (fn.coefficients.empty()) fail(f, el, "PolynomialFunction needs at least one coefficient");
  } else if (type == "SimmSpline") {
    fn.kind = FunctionSpec::Kind::SimmSpline;
    readKnots(f, el, fn, 2);
  } else if (type == "PiecewiseLinearFunction") {
    fn.kind = FunctionSpec::Kind::PiecewiseLinear;
    readKnots(f, el, fn, 2);
  } else if (type == "GCVSpline") {
    fn.kind = FunctionSpec::Kind::GCVSpline;
    // OpenSim writes x, the fitted B-spline coefficients, and (in newer versions) y.
    if (el.child("y")) readKnots(f, el, fn, 2);
    else if (el.child("x")) fn.x = numbers(f, el.child("x"));
    if (el.child("coefficients")) fn.coefficients = numbers(f, el.child("coefficients"));
    if (fn.y.empty() && fn.coefficients.size() != fn.x.size())
      fail(f, el, "GCVSpline needs y values or one coefficient per x value");
    if (fn.x.size() < 2) fail(f, el, "GCVSpline needs at least 2 knots");
    // OpenSim writes half_order (degree = 2*half_order - 1); accept an explicit degree too.
    if (el.child("degree"))
      fn.degree = wholeNumber(f, el.child("degree"), childNumber(f, el, "degree", 5));
    else if (el.child("half_order")) {
      const int half = wholeNumber(f, el.child("half_order"), childNumber(f, el, "half_order", 3));
      if (half < 1 || half > 4) fail(f, el.child("half_order"), "GCVSpline half_order must be 1 to 4, found " + std::to_string(half));
      fn.degree = 2 * half - 1;
    }
    if (fn.degree != 1 && fn.degree != 3 && fn.degree != 5 && fn.degree != 7)
      fail(f, el, "GCVSpline degree must be 1, 3, 5 or 7, found " + std::to_string(fn.degree));
  } else if (type == "MultiplierFunction") {
    fn.kind = FunctionSpec::Kind::Multiplier;
    fn.scale = childNumber(f, el, "scale", 1.0);
    const pugi::xml_node inner = findFunction(el, "function");
    if (!inner) fail(f, el, "MultiplierFunction without an inner <function>");
    fn.inner = std::make_shared<const FunctionSpec>(parseFunction(f, inner));
  } else {
    fail(f, el, "unknown function type '" + type + "'; expected one of " + functionTypeList());
  }
  return fn;
}

}  // namespace myoknee::io::detail
