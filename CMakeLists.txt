cmake_minimum_required(VERSION 3.22)
project(hexclimb VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Results must not depend on FMA contraction or fast-math reassociation.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)

find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# Clp (Debian coinor-libclp-dev, EPL): the LP solver of the statics (core/statics/).
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Boost REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Build facts stored with every sweep (reproducibility).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE HEXCLIMB_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HEXCLIMB_GIT_COMMIT)
  set(HEXCLIMB_GIT_COMMIT "unknown")
endif()
set(HEXCLIMB_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE} -ffp-contract=off")
configure_file(core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/hexclimb/version.hpp @ONLY)

# core/: physics, control, kinematics, gaits, stage programmes, simulation.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(hexclimb_core STATIC ${CORE_SOURCES})
target_include_directories(hexclimb_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(hexclimb_core PUBLIC PkgConfig::BULLET Eigen3::Eigen tomlplusplus::tomlplusplus
                      PRIVATE PkgConfig::CLP)
target_compile_definitions(hexclimb_core PUBLIC BT_USE_DOUBLE_PRECISION
                           HEXCLIMB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The layers, each library linked only to the ones below (tests/layers.test.sh checks the includes):
# core → experiments → analysis → cli.
# experiments/: manoeuvres, the runner (sweeps, SQLite store), margins, runs of scenarios.
file(GLOB_RECURSE EXP_SOURCES CONFIGURE_DEPENDS experiments/*.cpp)
add_library(hexclimb_experiments STATIC ${EXP_SOURCES})
target_link_libraries(hexclimb_experiments PUBLIC hexclimb_core SQLite::SQLite3 OpenMP::OpenMP_CXX Boost::boost)

# Code version of run keys (git commit, dirty flag, hash of the compiled sources), rewritten at
# every build when it changes; only experiments/runner/code_version.cpp includes it.
set(HEXCLIMB_CODE_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/hexclimb/code_version.hpp)
add_custom_target(hexclimb_code_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${HEXCLIMB_CODE_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/code_version.cmake
  BYPRODUCTS ${HEXCLIMB_CODE_VERSION_HEADER}
  COMMENT "Code version (git commit, dirty flag, source hash)")
add_dependencies(hexclimb_experiments hexclimb_code_version)

# analysis/: feasibility tables, reports (HTML/SVG), 3-D views of runs (view.*, view_replay.*).
file(GLOB_RECURSE ANALYSIS_SOURCES CONFIGURE_DEPENDS analysis/*.cpp)
add_library(hexclimb_analysis STATIC ${ANALYSIS_SOURCES})
target_link_libraries(hexclimb_analysis PUBLIC hexclimb_experiments)

# The 3-D viewer's page template and script (analysis/view/, see analysis/view.hpp), embedded as
# C++ strings at build time; three.js itself (Debian's libjs-three) is read when a view is written.
set(HEXCLIMB_VIEW_ASSETS ${CMAKE_BINARY_DIR}/generated/hexclimb/view_assets.cpp)
add_custom_command(OUTPUT ${HEXCLIMB_VIEW_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/analysis/view -DOUT=${HEXCLIMB_VIEW_ASSETS}
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_view.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/analysis/view/viewer.html ${CMAKE_SOURCE_DIR}/analysis/view/viewer.js
          ${CMAKE_SOURCE_DIR}/cmake/embed_view.cmake
  COMMENT "Embedding the 3-D viewer (analysis/view/)")
target_sources(hexclimb_analysis PRIVATE ${HEXCLIMB_VIEW_ASSETS})

# cli/: the command line, the top layer.
file(GLOB_RECURSE CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(hexclimb ${CLI_SOURCES})
target_link_libraries(hexclimb PRIVATE hexclimb_analysis CLI11::CLI11)

file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
if(BENCH_SOURCES)
  add_executable(hexclimb-bench ${BENCH_SOURCES})
  target_link_libraries(hexclimb-bench PRIVATE hexclimb_experiments benchmark::benchmark)
endif()

enable_testing()
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
list(FILTER TEST_SOURCES EXCLUDE REGEX "tests/statics/export_stances.cpp")
add_executable(hexclimb-tests ${TEST_SOURCES})
target_link_libraries(hexclimb-tests PRIVATE hexclimb_analysis GTest::gtest GTest::gtest_main)
target_compile_definitions(hexclimb-tests PRIVATE HEXCLIMB_BINARY="$<TARGET_FILE:hexclimb>")
add_dependencies(hexclimb-tests hexclimb)
include(GoogleTest)
gtest_discover_tests(hexclimb-tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# The statics against scipy's linprog: random stances exported by a small binary, μ* recomputed in python.
add_executable(hexclimb-statics-export tests/statics/export_stances.cpp)
target_link_libraries(hexclimb-statics-export PRIVATE hexclimb_core)
add_test(NAME statics_scipy_crosscheck
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/statics_crosscheck.sh $<TARGET_FILE:hexclimb-statics-export>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

# Shell-level tests (runner, cluster, report) live in tests/*.sh and register themselves here.
file(GLOB SHELL_TESTS CONFIGURE_DEPENDS tests/*.test.sh)
foreach(t ${SHELL_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${t} $<TARGET_FILE:hexclimb> WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)  # a part that cannot run here (tests/faults.test.sh)
endforeach()
# The documentation's commands (tests/docs.test.sh): about 1.5 min on 2 cores alone, within 3; the
# limit leaves room for the other tests under ctest -j 2.
set_tests_properties(docs PROPERTIES TIMEOUT 600)
