// Scanning text files for the readers: whole-file loading, numbered lines, fields and numbers.
// Internal to io/: numbers are parsed with std::from_chars (no streams, no locale).
#pragma once

#include "myoknee/error.h"

#include <string>
#include <string_view>

namespace myoknee::io::text {

/// The whole content of the file at `path`. Throws InputError naming the file when it cannot
/// be opened or read.
std::string readFile(const std::string& path);

/// Walks the lines of a text (LF or CRLF line ends), numbering them from 1. A UTF-8 byte-order
/// mark at the start (what Excel and Notepad write before a CSV or text file) is skipped: it is
/// not part of the first line, whose text would otherwise differ from what the user sees.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }
  /// Sets `line` to the next line without its line end; returns false at the end of the text.
  bool next(std::string_view& line);
  /// Number (1-based) of the line last returned by next(), 0 before the first.
  int lineNumber() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

/// `s` without leading and trailing spaces, tabs and carriage returns.
std::string_view trim(std::string_view s);

/// Whether `s` holds only spaces, tabs and carriage returns.
inline bool isBlank(std::string_view s) { return trim(s).empty(); }

/// Whether `c` separates whitespace-delimited fields (space, tab, carriage return).
inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// Splits off the next field of `s` separated by white space of any kind (spaces, tabs, line
/// ends, form and vertical feeds, so that it also walks the text of a multi-line element);
/// empty when only white space is left.
std::string_view nextToken(std::string_view& s);

/// Outcome of parsing a number.
enum class NumberStatus { ok, notANumber, outOfRange };

/// Parses all of `s` as one double (decimal or scientific, optional sign, "nan", "inf").
/// Anything left over after the number makes it notANumber.
NumberStatus parseDouble(std::string_view s, double& value);

/// Parses all of `s` as an integer with an optional sign (a leading '+' as parseDouble takes
/// it); false if it is not one.
bool parseInteger(std::string_view s, long& value);

/// Parses all of `s` (trimmed) as a non-negative integer; false if it is not one.
bool parseCount(std::string_view s, long& value);

/// A count read from a file's header (nRows, NumFrames) as a capacity to reserve: the count, but no
/// more than the items `bytes` of text can hold at `minBytesPerItem` each. Counts in headers are
/// hints, never allocation sizes: a header that says nRows=99999999999 over a few kilobytes reserves
/// what the kilobytes hold, and the reader's check of the count against the rows it found names the lie.
std::size_t capacityHint(long count, std::size_t bytes, std::size_t minBytesPerItem);

/// "line N", the conventional `where` of an InputError for line N.
std::string lineRef(int number);

/// The 1-based line of byte `offset` in `content` (parse errors of XML readers are given by line).
int lineAtOffset(std::string_view content, std::ptrdiff_t offset);

/// `s` with every byte outside printable ASCII written as \xNN (garbage in a message stays readable).
std::string printable(std::string_view s);

/// `s` in single quotes for a message, shortened to 40 characters (error.h).
using myoknee::inQuotes;

/// Appends the shortest decimal that reads back to exactly `v` (NaN written as OpenSim does).
void appendNumber(std::string& out, double v);

}  // namespace myoknee::io::text
