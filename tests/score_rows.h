// The value of one row of a score table (study/score.h's tidy rows), for tests that check scores.
#pragma once

#include "myoknee/io/score_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace myoknee::test {

/// The row's value; a test failure (and NaN) when the table has no such row.
inline double score(const std::vector<io::ScoreRow>& rows, const std::string& quantity, const std::string& item, const std::string& window,
                    const std::string& metric) {
  for (const auto& r : rows)
    if (r.quantity == quantity && r.item == item && r.window == window && r.metric == metric) return r.value;
  ADD_FAILURE() << "no row " << quantity << "/" << item << "/" << window << "/" << metric;
  return std::nan("");
}

}  // namespace myoknee::test
