#include "myoknee/io/degrees_rule.h"

#include "myoknee/error.h"

#include <algorithm>

namespace myoknee::io {

DegreesRule degreesRule(const Table& table) {
  const auto it = table.header.find(kDegreesRuleKey);
  if (it != table.header.end()) {
    if (it->second == "OpenSim4") return DegreesRule::OpenSim4;
    if (it->second == "OpenSim3") return DegreesRule::OpenSim3;
    throw InputError(inputMessage(table.source, std::string(kDegreesRuleKey) + "=" + it->second, "expected OpenSim4 or OpenSim3"));
  }
  const bool opensim3 = std::any_of(table.comments.begin(), table.comments.end(),
                                    [](const std::string& c) { return c.find("Angles are in degrees.") != std::string::npos; });
  return opensim3 ? DegreesRule::OpenSim3 : DegreesRule::OpenSim4;
}

void markOpenSim4DegreesRule(Table& table) {
  table.header[kDegreesRuleKey] = "OpenSim4";
  table.comments.erase(std::remove(table.comments.begin(), table.comments.end(), std::string("Angles are in degrees.")),
                       table.comments.end());
  table.comments.push_back(
      "Degrees rule OpenSim4 (key coordinateDegreesRule): rotational coordinates in degrees, coupled ones "
      "(e.g. knee_angle_r_beta) unconverted, as OpenSim 4 writes and reads them.");
}

}  // namespace myoknee::io
