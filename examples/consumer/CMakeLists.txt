# An example of another C++ project using the installed myoknee:
#   cmake --install build --prefix /opt/myoknee
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/opt/myoknee
#   cmake --build build-consumer && build-consumer/consumer out.sto
# The test InstalledPackage.ExampleConsumerBuildsAndRuns does this on every CI run.
cmake_minimum_required(VERSION 3.25)
project(myoknee_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(myoknee 0.1 REQUIRED CONFIG)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE myoknee::myoknee)

# Every installed header in one translation unit: the public headers need nothing beyond what
# find_package(myoknee) brings (Simbody, Eigen).
get_target_property(myoknee_include_dirs myoknee::myoknee INTERFACE_INCLUDE_DIRECTORIES)
set(all_headers_cpp "${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp")
set(all_headers_text "// Generated: every header find_package(myoknee) installs.\n")
foreach(dir ${myoknee_include_dirs})
  file(GLOB_RECURSE headers RELATIVE "${dir}" "${dir}/myoknee/*.h")
  list(SORT headers)
  foreach(h ${headers})
    string(APPEND all_headers_text "#include \"${h}\"\n")
  endforeach()
endforeach()
file(WRITE "${all_headers_cpp}.in" "${all_headers_text}")
configure_file("${all_headers_cpp}.in" "${all_headers_cpp}" COPYONLY)
add_library(all_headers OBJECT "${all_headers_cpp}")
target_link_libraries(all_headers PRIVATE myoknee::myoknee)
add_dependencies(consumer all_headers)
