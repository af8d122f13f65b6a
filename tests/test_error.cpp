#include "myoknee/error.h"

#include <gtest/gtest.h>

TEST(Error, MessageNamesFileWhereAndWhat) {
  EXPECT_EQ(myoknee::inputMessage("a.osim", "line 3", "expected a number"), "a.osim: line 3: expected a number");
  EXPECT_EQ(myoknee::inputMessage("", "", "x"), "x");
}
