// The labelled time series (myoknee/table.h), the core type below the readers: a table of zeros,
// columns by label, and a missing column named with the table's file and some of its labels.
#include "myoknee/table.h"

#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(Table, MakeTableIsZerosOfTheGivenShape) {
  const Table t = makeTable("forces", {"a", "b", "c"}, {0.0, 0.01});
  EXPECT_EQ(t.name, "forces");
  EXPECT_EQ(t.rows(), 2);
  ASSERT_EQ(t.data.rows(), 2);
  ASSERT_EQ(t.data.cols(), 3);
  EXPECT_EQ(t.data.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(t.timeLabel, "time");
  EXPECT_FALSE(t.inDegrees);
}

TEST(Table, ColumnsByLabelAndAMissingOneNamedWithTheFile) {
  std::vector<std::string> labels;
  for (int k = 0; k < 10; ++k) labels.push_back("c" + std::to_string(k));
  Table t = makeTable("t", labels, {0.0});
  t.source = "trial.sto";
  EXPECT_EQ(t.column("c3"), 3);
  EXPECT_EQ(t.column("knee"), -1);
  EXPECT_EQ(t.requireColumn("c9"), 9);
  // Eight of the ten labels are shown, then "...".
  test::expectInputError([&] { t.requireColumn("knee_flex_r"); },
                         {"trial.sto: missing column 'knee_flex_r' (the table has 10 columns: c0, c1, c2, c3, c4, c5, c6, c7, ...)"});
}
