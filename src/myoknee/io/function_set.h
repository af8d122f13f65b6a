// OpenSim FunctionSet XML files (e.g. COMAK-IK's secondary_coordinate_constraint_functions.xml):
// <OpenSimDocument><FunctionSet name=…><objects><SimmSpline name="knee_add_r"><x>…</x><y>…</y>
// </SimmSpline>…</objects></FunctionSet></OpenSimDocument>.
#pragma once

#include "myoknee/model/spec.h"

#include <string>
#include <vector>

namespace myoknee::io {

/// A function of the set with its name (a coordinate name, or a component path whose last
/// segment is the coordinate, as COMAK writes them).
struct NamedFunction {
  std::string name;
  model::FunctionSpec function;
};

/// Reads every function in the FunctionSet (any Function type the .osim reader supports).
/// Throws InputError for a missing file, malformed XML, no FunctionSet element, a function
/// without a name, or a bad function (with its element and line).
std::vector<NamedFunction> readFunctionSet(const std::string& path);

/// Writes `functions` as a FunctionSet named `setName` (SimmSpline, PiecewiseLinearFunction,
/// Constant, LinearFunction; 17 significant digits), atomically. Throws InputError for another
/// kind.
void writeFunctionSet(const std::string& path, const std::string& setName, const std::vector<NamedFunction>& functions);

/// The name under which COMAK (and `myoknee passive-flexion`) writes a coordinate's function:
/// its component path, /jointset/<joint>/<coordinate>.
std::string coordinatePath(const std::string& joint, const std::string& coordinate);

/// True when a function named `functionName` belongs to coordinate `coordinate` of `joint`:
/// the bare coordinate name or its path /jointset/<joint>/<coordinate> (readers accept both).
bool namesCoordinate(const std::string& functionName, const std::string& joint, const std::string& coordinate);

/// The function whose name, or last path segment, equals `name`; nullptr if none.
const NamedFunction* findFunction(const std::vector<NamedFunction>& functions, const std::string& name);

}  // namespace myoknee::io
