#include "myoknee/table.h"

#include "myoknee/error.h"

#include <algorithm>

namespace myoknee {

Table makeTable(const std::string& name, const std::vector<std::string>& labels, const std::vector<double>& time) {
  Table t;
  t.name = name;
  t.labels = labels;
  t.time = time;
  t.data = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(time.size()), static_cast<Eigen::Index>(labels.size()));
  return t;
}

int Table::column(const std::string& label) const {
  for (std::size_t k = 0; k < labels.size(); ++k)
    if (labels[k] == label) return static_cast<int>(k);
  return -1;
}

int Table::requireColumn(const std::string& label) const {
  const int k = column(label);
  if (k >= 0) return k;
  // Name a few of the columns that do exist, to make a misspelling obvious.
  std::string some;
  const std::size_t shown = std::min<std::size_t>(labels.size(), 8);
  for (std::size_t i = 0; i < shown; ++i) some += (i ? ", " : "") + labels[i];
  if (shown < labels.size()) some += ", ...";
  throw InputError(inputMessage(source, "", "missing column " + inQuotes(label) + " (the table has " +
                                                std::to_string(labels.size()) + " columns: " + some + ")"));
}

}  // namespace myoknee
