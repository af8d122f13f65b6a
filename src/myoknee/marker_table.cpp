#include "myoknee/marker_table.h"

namespace myoknee {

int MarkerTable::marker(const std::string& name) const {
  for (std::size_t k = 0; k < markers.size(); ++k)
    if (markers[k] == name) return static_cast<int>(k);
  return -1;
}

}  // namespace myoknee
