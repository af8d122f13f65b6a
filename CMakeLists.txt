cmake_minimum_required(VERSION 3.25)
project(myoknee VERSION 0.1.0 LANGUAGES CXX)

# C++17: Simbody 3.7's headers do not compile as C++20 with GCC 12 (ambiguous rewritten
# operator== of its index types), and every part of the core includes them.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Debian builds Simbody 3.7 with assertions on, and some of its inline code depends on NDEBUG:
# compiling our code with -DNDEBUG breaks the ABI (crashes in realizeTopology). Release keeps
# asserts on.
set(CMAKE_CXX_FLAGS_RELEASE "-O3")
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MYOKNEE_BUILD_TESTS "Build the unit and reference tests" ON)
option(MYOKNEE_BUILD_BENCH "Build the Google Benchmark programs" ON)
# A second build (build-asan in .ci/run) runs the tests under AddressSanitizer and
# UndefinedBehaviorSanitizer; any report stops the program (no recovery).
option(MYOKNEE_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
# libFuzzer targets for the readers (fuzz/, clang only; fuzz/run runs them).
option(MYOKNEE_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang; implies the sanitizers)" OFF)
if(MYOKNEE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MYOKNEE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(MYOKNEE_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(MYOKNEE_SANITIZE)
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -g")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Simbody REQUIRED CONFIG)
find_package(Eigen3 REQUIRED CONFIG)
find_package(pugixml REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(spdlog REQUIRED CONFIG)
find_package(CLI11 QUIET CONFIG)
find_package(PkgConfig REQUIRED)
# IPOPT has no CMake config; its pkg-config file gives /usr/include/coin and the libraries.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(nlohmann_json REQUIRED CONFIG)
# Embree 3 (libembree-dev): the BVH of the contact meshes; private to the library.
find_package(embree 3 REQUIRED CONFIG)
# oneTBB (libtbb-dev): the study runs trials × variants in parallel (study/study_runner.cpp).
find_package(TBB REQUIRED CONFIG)
# zlib (zlib1g-dev): the compressed .vtp pressure maps (io/contact_vtp.cpp; the tests inflate them).
find_package(ZLIB REQUIRED)

# The library: one concept per file under src/myoknee/<area>/. Shared by default, so other C++
# projects link the installed libmyoknee.so (find_package(myoknee), below); -DBUILD_SHARED_LIBS=OFF
# gives a static one.
option(BUILD_SHARED_LIBS "Build libmyoknee as a shared library" ON)
include(GNUInstallDirs)
file(GLOB_RECURSE MYOKNEE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/myoknee/*.cpp)
add_library(myoknee ${MYOKNEE_SOURCES})
add_library(myoknee::myoknee ALIAS myoknee)
set_target_properties(myoknee PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# The version every output file names (src/myoknee/version.h); set on one file, so a new version
# rebuilds that file only.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/myoknee/version.cpp PROPERTIES
                            COMPILE_DEFINITIONS "MYOKNEE_VERSION_STRING=\"${PROJECT_VERSION}\"")
target_include_directories(myoknee PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(myoknee PUBLIC SimTKsimbody SimTKmath SimTKcommon Eigen3::Eigen
                      PRIVATE pugixml::pugixml fmt::fmt spdlog::spdlog PkgConfig::IPOPT embree TBB::tbb ZLIB::ZLIB)
target_compile_options(myoknee PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Simbody's headers use std::iterator, deprecated in C++17.
target_compile_options(myoknee PUBLIC -Wno-deprecated-declarations)

# The command-line tool.
file(GLOB MYOKNEE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/myoknee/*.cpp)
add_executable(myoknee_cli ${MYOKNEE_APP_SOURCES})
set_target_properties(myoknee_cli PROPERTIES OUTPUT_NAME myoknee)
target_link_libraries(myoknee_cli PRIVATE myoknee fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)
target_include_directories(myoknee_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/apps/myoknee)
# The installed tool finds the installed library next to it (lib/ beside bin/).
set_target_properties(myoknee_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# `cmake --install build --prefix P`: the tool, the library, its headers and a CMake package, so a
# consumer writes find_package(myoknee) and links myoknee::myoknee (examples/consumer; CI builds it).
# The private dependencies (pugixml, fmt, spdlog, IPOPT, Embree, TBB, zlib) stay inside the shared
# library; its public headers need Simbody and Eigen only, which the package config finds.
include(CMakePackageConfigHelpers)
install(TARGETS myoknee myoknee_cli EXPORT myokneeTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Five headers are the library's own plumbing (the XML readers' pugixml and fmt helpers, the frame
# resolver, the knee graft's internal state) and are not installed; every other header compiles on its own with Simbody and Eigen (examples/consumer
# includes them all).
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/src/myoknee DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
        PATTERN "osim_xml.h" EXCLUDE PATTERN "tool_settings_xml.h" EXCLUDE PATTERN "osim_reader.h" EXCLUDE
        PATTERN "frame_resolver.h" EXCLUDE PATTERN "knee_graft_detail.h" EXCLUDE)
install(EXPORT myokneeTargets NAMESPACE myoknee:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/myoknee)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/myokneeConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/myokneeConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/myoknee)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/myokneeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/myokneeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/myokneeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/myoknee)

if(MYOKNEE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE MYOKNEE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(myoknee_tests ${MYOKNEE_TEST_SOURCES})
  target_link_libraries(myoknee_tests PRIVATE myoknee GTest::gtest GTest::gtest_main pugixml::pugixml fmt::fmt ZLIB::ZLIB TBB::tbb)
  target_compile_definitions(myoknee_tests PRIVATE
    MYOKNEE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    MYOKNEE_FIGURES_DIR="${CMAKE_CURRENT_BINARY_DIR}/figures"
    MYOKNEE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/test-tmp"
    MYOKNEE_CLI="$<TARGET_FILE:myoknee_cli>"
    MYOKNEE_PROJECT_VERSION="${PROJECT_VERSION}")
  add_dependencies(myoknee_tests myoknee_cli)
  include(GoogleTest)
  # The figures the tests record (tests/figures.h) are checked against docs/validation.md after
  # every test has run: ValidationFiguresReset clears them first, ValidationFiguresMatchTheDocs
  # compares them last (ctest fixtures order the three, also under -j).
  # The two whole-study tests (the DM study with both calibrations, about 4 min on an idle 2-core
  # machine; the DM bouncy calibration loop, about 1.5 min) get a longer limit than the others: a CI
  # run on a loaded machine took the DM study past 900 s.
  set(MYOKNEE_LONG_TESTS "CliDmStudy.*:SubjectCalibration.DmBouncyLoop*")
  gtest_discover_tests(myoknee_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${MYOKNEE_LONG_TESTS}" PROPERTIES TIMEOUT 900
                       FIXTURES_REQUIRED validation_figures_reset FIXTURES_SETUP validation_figures)
  gtest_discover_tests(myoknee_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${MYOKNEE_LONG_TESTS}" PROPERTIES TIMEOUT 2400
                       FIXTURES_REQUIRED validation_figures_reset FIXTURES_SETUP validation_figures)
  add_test(NAME ValidationFiguresReset COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/figures)
  set_tests_properties(ValidationFiguresReset PROPERTIES FIXTURES_SETUP validation_figures_reset)
  add_test(NAME ValidationFiguresMatchTheDocs
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures/check_validation_figures.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/docs/validation.md ${CMAKE_CURRENT_BINARY_DIR}/figures)
  set_tests_properties(ValidationFiguresMatchTheDocs PROPERTIES FIXTURES_REQUIRED validation_figures SKIP_RETURN_CODE 77)
  # myoknee stats against statsmodels' AnovaRM and scipy's ttest_rel on one score table (its
  # figures go with the others'; skipped, exit 77, without statsmodels outside CI).
  add_test(NAME StatsmodelsAgreement
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures/statsmodels_agreement.py
                   $<TARGET_FILE:myoknee_cli> ${CMAKE_CURRENT_BINARY_DIR}/test-tmp/statsmodels ${CMAKE_CURRENT_BINARY_DIR}/figures)
  set_tests_properties(StatsmodelsAgreement PROPERTIES SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED validation_figures_reset FIXTURES_SETUP validation_figures)
  # The significance brackets myoknee report draws against scipy's ttest_rel with statsmodels'
  # Bonferroni correction on the same synthetic score table (none of myoknee's statistics code).
  add_test(NAME ReportBracketsAgreement
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures/report_brackets_agreement.py
                   $<TARGET_FILE:myoknee_cli> ${CMAKE_CURRENT_BINARY_DIR}/test-tmp/report-brackets ${CMAKE_CURRENT_BINARY_DIR}/figures)
  set_tests_properties(ReportBracketsAgreement PROPERTIES SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED validation_figures_reset FIXTURES_SETUP validation_figures)
  # cmake --install into a temporary prefix, then examples/consumer built with find_package(myoknee)
  # and run, and the installed tool's --version (about 30 s: the consumer includes every header).
  add_test(NAME InstalledPackage.ExampleConsumerBuildsAndRuns
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures/check_install.sh ${CMAKE_CURRENT_BINARY_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CXX_COMPILER} ${PROJECT_VERSION})
  set_tests_properties(InstalledPackage.ExampleConsumerBuildsAndRuns PROPERTIES TIMEOUT 600)
  # Under CI a reference test whose data is missing fails instead of skipping (tests/shared_data.h).
  add_test(NAME CiFailsWhenSharedDataIsMissing
           COMMAND myoknee_tests --gtest_filter=InverseDynamicsTrial.JamWalkingReproducesOpenSim)
  set_tests_properties(CiFailsWhenSharedDataIsMissing PROPERTIES
                       ENVIRONMENT "CI=true;MYOKNEE_DATA=${CMAKE_CURRENT_BINARY_DIR}/no-such-data"
                       PASS_REGULAR_EXPRESSION "CI: shared data not found")
endif()

if(MYOKNEE_FUZZ)
  file(GLOB MYOKNEE_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(src ${MYOKNEE_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE myoknee)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(MYOKNEE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB MYOKNEE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${MYOKNEE_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE myoknee benchmark::benchmark TBB::tbb)
    target_compile_definitions(${name} PRIVATE MYOKNEE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
  if(MYOKNEE_BUILD_TESTS)
    # scripts/bench (CI runs it --short after the tests) on one synthetic-data bench: it runs, reads
    # Google Benchmark's JSON and prints the table (exit 1 on any error, or when no stage ran). No timing is checked.
    add_test(NAME BenchScriptRunsOneBench
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bench --build ${CMAKE_CURRENT_BINARY_DIR} --short
                     --benches-only --filter ^BM_ZeroPhaseBandpassOneChannel)
    set_tests_properties(BenchScriptRunsOneBench PROPERTIES TIMEOUT 120)
  endif()
endif()
