// Figures that tests print and docs/validation.md quotes: recorded here, checked against the page.
//
// A test calls MYOKNEE_FIGURE("name", value) for a figure the page states; the key is
// "<Suite>.<Test>/<name>". The value is printed and written to $MYOKNEE_FIGURES_DIR/<key>. In the
// page the figure is written `<!--fig:Suite.Test/name-->3.2e-9`; after the whole suite has run,
// tests/fixtures/check_validation_figures.py (the ctest test ValidationFiguresMatchTheDocs) checks
// that every marked number in the page equals its recorded value at the precision the page gives,
// so a figure that drifts, or a test that stops recording it, fails the suite.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace myoknee::test {

/// Records `value` as figure `name` of the running test (see above) and returns it.
inline double recordFigure(const std::string& name, double value) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string key = std::string(info->test_suite_name()) + "." + info->name() + "/" + name;
  const std::filesystem::path dir = MYOKNEE_FIGURES_DIR;
  std::filesystem::create_directories((dir / key).parent_path());
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", value);
  std::ofstream(dir / key) << text << "\n";
  std::printf("figure %s = %.6g\n", key.c_str(), value);
  return value;
}

}  // namespace myoknee::test

#define MYOKNEE_FIGURE(name, value) ::myoknee::test::recordFigure(name, value)
