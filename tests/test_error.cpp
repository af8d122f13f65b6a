#include "myoknee/error.h"

#include <gtest/gtest.h>

TEST(Error, MessageNamesFileWhereAndWhat) {
  EXPECT_EQ(myoknee::inputMessage("a.osim", "line 3", "expected a number"), "a.osim: line 3: expected a number");
  EXPECT_EQ(myoknee::inputMessage("", "", "x"), "x");
}

TEST(Error, InQuotesShortensLongTextTo40Characters) {
  EXPECT_EQ(myoknee::inQuotes("knee_flex_r"), "'knee_flex_r'");
  const std::string longer(45, 'x');
  EXPECT_EQ(myoknee::inQuotes(longer), "'" + std::string(40, 'x') + "...'");
}
