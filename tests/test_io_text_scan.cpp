#include "myoknee/io/text_scan.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee::io::text;

TEST(TextScan, LinesAreNumberedAndLoseTheirEnds) {
  LineReader lines("a\r\n\nlast");
  std::string_view line;
  ASSERT_TRUE(lines.next(line));
  EXPECT_EQ(line, "a");
  EXPECT_EQ(lines.lineNumber(), 1);
  ASSERT_TRUE(lines.next(line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(lines.next(line));
  EXPECT_EQ(line, "last");
  EXPECT_EQ(lines.lineNumber(), 3);
  EXPECT_FALSE(lines.next(line));
}

TEST(TextScan, ParseDoubleTakesWholeTokensOnly) {
  double v = 0;
  EXPECT_EQ(parseDouble("+2.5e-3", v), NumberStatus::ok);
  EXPECT_EQ(v, 2.5e-3);
  EXPECT_EQ(parseDouble("-0", v), NumberStatus::ok);
  EXPECT_TRUE(std::signbit(v));
  EXPECT_EQ(parseDouble("NaN", v), NumberStatus::ok);
  EXPECT_TRUE(std::isnan(v));
  EXPECT_EQ(parseDouble("5e-324", v), NumberStatus::ok);
  EXPECT_GT(v, 0.0);
  EXPECT_EQ(parseDouble("1e999", v), NumberStatus::outOfRange);
  EXPECT_EQ(parseDouble("1.5x", v), NumberStatus::notANumber);
  EXPECT_EQ(parseDouble("", v), NumberStatus::notANumber);
  EXPECT_EQ(parseDouble("+", v), NumberStatus::notANumber);
  EXPECT_EQ(parseDouble("+-1", v), NumberStatus::notANumber);
}

TEST(TextScan, CountsTrimAndQuotes) {
  long n = 0;
  EXPECT_TRUE(parseCount("  515 ", n));
  EXPECT_EQ(n, 515);
  EXPECT_FALSE(parseCount("-1", n));
  EXPECT_FALSE(parseCount("5.0", n));
  EXPECT_EQ(trim(" \t x y \r"), "x y");
  EXPECT_TRUE(isBlank(" \t\r"));
  EXPECT_EQ(lineRef(7), "line 7");
  EXPECT_EQ(inQuotes("ab"), "'ab'");
  EXPECT_EQ(inQuotes(std::string(50, 'x')), "'" + std::string(40, 'x') + "...'");
}

TEST(TextScan, TokensAreSplitAtAnyWhiteSpace) {
  std::string_view s = "  v\t1.5\r\n-2 \f3\v\n";
  EXPECT_EQ(nextToken(s), "v");
  EXPECT_EQ(nextToken(s), "1.5");
  EXPECT_EQ(nextToken(s), "-2");
  EXPECT_EQ(nextToken(s), "3");
  EXPECT_EQ(nextToken(s), "");
  EXPECT_EQ(nextToken(s), "");
}

TEST(TextScan, ParseIntegerTakesASignAndWholeTokensOnly) {
  long n = 0;
  EXPECT_TRUE(parseInteger("-3", n));
  EXPECT_EQ(n, -3);
  EXPECT_TRUE(parseInteger("+12", n));
  EXPECT_EQ(n, 12);
  EXPECT_FALSE(parseInteger("", n));
  EXPECT_FALSE(parseInteger("+", n));
  EXPECT_FALSE(parseInteger("+-1", n));
  EXPECT_FALSE(parseInteger("4/5", n));
  EXPECT_FALSE(parseInteger("1.0", n));
}

// A UTF-8 byte-order mark (Excel's CSV, Notepad's text) is not part of the first line.
TEST(TextScan, AByteOrderMarkIsNotPartOfTheFirstLine) {
  LineReader lines("\xEF\xBB\xBFtime\tq\r\n0\t1\n");
  std::string_view line;
  ASSERT_TRUE(lines.next(line));
  EXPECT_EQ(line, "time\tq");
  EXPECT_EQ(lines.lineNumber(), 1);
  LineReader inside("a\n\xEF\xBB\xBF" "b\n");  // only at the start of the text
  ASSERT_TRUE(inside.next(line));
  ASSERT_TRUE(inside.next(line));
  EXPECT_EQ(line, "\xEF\xBB\xBF" "b");
}

// Header counts are hints: the capacity is what the text can hold, whatever the count says.
TEST(TextScan, CapacityHintIsBoundedByTheBytes) {
  EXPECT_EQ(capacityHint(100, 1 << 20, 10), 100u);
  EXPECT_EQ(capacityHint(99999999999L, 5000, 50), 101u);
  EXPECT_EQ(capacityHint(-1, 5000, 50), 0u);
  EXPECT_EQ(capacityHint(0, 5000, 50), 0u);
  EXPECT_EQ(capacityHint(10, 5000, 0), 10u);
}
