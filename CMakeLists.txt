cmake_minimum_required(VERSION 3.25)
project(erts VERSION 0.1.0 LANGUAGES CXX)  # CHANGELOG.md

# Release by default: the golden digests hold for the default Release flags on Debian 12.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(DEFINED ENV{CI} AND NOT "$ENV{CI}" STREQUAL "" AND NOT "$ENV{CI}" STREQUAL "false")
  set(_werror_default ON)
else()
  set(_werror_default OFF)
endif()
option(ERTS_WERROR "Treat warnings as errors (on when CI is set)" ${_werror_default})
option(ERTS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ERTS_FUZZ "Build the libFuzzer targets fuzz/*_fuzz.cpp (clang only; `make fuzz`)" OFF)
option(ERTS_NATIVE "Use -march=native (bitwise reproducibility then holds on this machine only)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-psabi
  # Determinism contract: no fused multiply-add contraction, no fast-math.
  -ffp-contract=off -fno-fast-math)
# Eigen's heap blocks (the networks' parameters, gradients and activations) start on a 64-byte
# cache line, so an AVX-512 kernel's vector loads of a column never straddle two lines:
# nn_bench's LstmProductShapes runs the recurrence's 2-column product 1.6x faster on aligned
# weights. Only where blocks start changes (fixed-size types keep the ISA's alignment), and
# Eigen's SSE2 code treats a 64-byte-aligned block as the 16-byte-aligned one it was: the same
# bits (docs/performance.md).
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=64)
# -Werror applies to the plain build, which CI builds first (`make test`). The ASan/UBSan build
# does not turn warnings into errors: GCC's flow warnings see the instrumented code, and GCC 12
# reports -Wmaybe-uninitialized inside libstdc++'s <regex> there (a false positive its manual
# warns of for -fsanitize=address); leaving -Werror off there keeps that false positive from
# failing `make test-sanitize` when CI=true turns ERTS_WERROR on.
if(ERTS_WERROR AND NOT ERTS_SANITIZE AND NOT ERTS_FUZZ)
  add_compile_options(-Werror)
endif()
if(ERTS_NATIVE)
  add_compile_options(-march=native)
endif()
if(ERTS_SANITIZE)
  # -O1 -g1 (after the build type's flags, so they win): ASan's own recommendation for speed
  # with usable reports (line tables for its stack traces); measured on the project's 2-core
  # machine, it halves a sanitized translation unit's compile time against -O2 -g
  # (docs/performance.md). Results do not depend on it: no contraction, no fast-math.
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ERTS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ERTS_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every object carries libFuzzer's coverage and ASan + UBSan; the fuzz targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d REQUIRED)
find_package(Freetype REQUIRED)  # envs/box2d/car_racing_text: CarRacing's reward counter
set(ERTS_CAR_RACING_FONT /usr/share/fonts/truetype/freefont/FreeSansBold.ttf)
if(NOT EXISTS ${ERTS_CAR_RACING_FONT})
  message(FATAL_ERROR "${ERTS_CAR_RACING_FONT} is missing (CarRacing-v3's reward counter font): "
                      "install Debian's fonts-freefont-ttf (scripts/install-deps)")
endif()
find_package(SUNDIALS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)  # libyaml: the manifest parser
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

# ---- Python bindings (python/, docs/python.md) -------------------------------------------------
# The extension module erts._erts (pybind11) and its pytest suite, built when pybind11 and
# Python 3's development files are found (Debian's /usr/bin/python3, which has numpy, unless
# Python3_EXECUTABLE says otherwise). Off under ERTS_SANITIZE: an ASan-instrumented module
# cannot be loaded into an uninstrumented interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the bindings")
endif()
set(_python_default OFF)
if(NOT ERTS_SANITIZE AND NOT ERTS_FUZZ)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
    if(pybind11_FOUND)
      set(_python_default ON)
    endif()
  endif()
endif()
option(ERTS_PYTHON "Build the Python module erts (python/, needs pybind11 and python3-dev)"
       ${_python_default})
if(ERTS_PYTHON)
  if(ERTS_SANITIZE OR ERTS_FUZZ)
    message(FATAL_ERROR "ERTS_PYTHON cannot be combined with ERTS_SANITIZE or ERTS_FUZZ")
  endif()
  if(NOT pybind11_FOUND)
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG REQUIRED)
  endif()
  # The static libraries are linked into a shared module: position-independent code (no
  # change to any arithmetic).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  enable_testing()
  add_subdirectory(python)
endif()
# ---- end of the Python bindings block ----------------------------------------------------------

# SuiteSparseQR (reports/effects: the factorial effects model). Debian 12's libsuitesparse-dev
# ships neither a CMake config nor a pkg-config file, so the headers and libraries are found by
# name (no network); Eigen's <Eigen/SPQRSupport> includes SuiteSparseQR.hpp.
find_path(SUITESPARSE_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse REQUIRED)
find_library(SPQR_LIBRARY spqr REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(erts_suitesparse INTERFACE)
target_include_directories(erts_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(erts_suitesparse INTERFACE ${SPQR_LIBRARY} ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# The tests' data (Gymnasium recordings, numpy generator outputs) is carried in the repository.
set(ERTS_TESTDATA_DIR "${CMAKE_SOURCE_DIR}/tests/data")

# One library per folder; a folder's .cpp files are globbed so that a new component touches
# only its own files, one registration line and its test.
function(erts_module name)
  cmake_parse_arguments(M "" "" "DIRS;DEPS" ${ARGN})
  set(srcs)
  foreach(d ${M_DIRS})
    file(GLOB _s CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/${d}/*.cpp")
    list(APPEND srcs ${_s})
  endforeach()
  list(FILTER srcs EXCLUDE REGEX ".*/main\\.cpp$")
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${M_DEPS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${M_DEPS})
  endif()
endfunction()

erts_module(erts_core DIRS core DEPS nlohmann_json::nlohmann_json)
erts_module(erts_rng DIRS envs/rng DEPS erts_core)
erts_module(erts_envs DIRS envs envs/classic DEPS erts_rng SUNDIALS::cvode)
erts_module(erts_box2d DIRS envs/box2d DEPS erts_envs box2d::box2d Freetype::Freetype)
target_compile_definitions(erts_box2d PRIVATE ERTS_CAR_RACING_FONT="${ERTS_CAR_RACING_FONT}")
# envs/box2d/box2d23_*.cpp define libbox2d functions, most as Box2D 2.3 has them, interposing
# the library's (see box2d23_toi.hpp). Most are called only by libbox2d or by each other, so
# every executable linking erts_box2d is made to pull in each of those objects by one of its
# symbols, so that no link order can leave a libbox2d definition in place: b2World::Solve,
# b2World::SolveTOI, b2DynamicTree::MoveProxy (with b2Fixture::Synchronize), b2CollidePolygons,
# b2CollideEdgeAndPolygon, b2RevoluteJoint::SetMotorSpeed (with SetMaxMotorTorque), and
# box2d23_step.cpp's b2World::Step (2.4.1's without the phase timers; erts calls it by name).
target_link_options(erts_box2d INTERFACE
  "LINKER:-u,_ZN7b2World4StepEfii"
  "LINKER:-u,_ZN7b2World5SolveERK10b2TimeStep"
  "LINKER:-u,_ZN7b2World8SolveTOIERK10b2TimeStep"
  "LINKER:-u,_ZN13b2DynamicTree9MoveProxyEiRK6b2AABBRK6b2Vec2"
  "LINKER:-u,_Z17b2CollidePolygonsP10b2ManifoldPK14b2PolygonShapeRK11b2TransformS3_S6_"
  "LINKER:-u,_Z23b2CollideEdgeAndPolygonP10b2ManifoldPK11b2EdgeShapeRK11b2TransformPK14b2PolygonShapeS6_"
  "LINKER:-u,_ZN15b2RevoluteJoint13SetMotorSpeedEf")
erts_module(erts_nn DIRS components/nn DEPS erts_rng Eigen3::Eigen)
# kernels.cpp's results must not depend on the instruction set it dispatches to: no contraction
# of a multiply and an add into one FMA; and sqrt without errno, so that Adam's loop vectorises
# (IEEE sqrt is correctly rounded in either form, and no input is negative; kernels.hpp).
set_source_files_properties(components/nn/kernels.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno")
erts_module(erts_components
  DIRS components components/temperature components/replay components/torso components/agents
       components/objective components/advantage components/entropy components/normalize
       components/world_model components/uncertainty
  DEPS erts_nn erts_envs)
erts_module(erts_reports DIRS reports DEPS erts_core nlohmann_json::nlohmann_json Eigen3::Eigen erts_suitesparse)
erts_module(erts_study DIRS study
  DEPS erts_components erts_box2d erts_reports PkgConfig::LIBYAML SQLite::SQLite3 Threads::Threads CLI11::CLI11)
# Files that share heavy headers and were written apart for their reader are compiled together
# (CMake's unity build, one translation unit a group; the other files one by one):
# - cli: the subcommands (study/cli.cpp, study/cmd_*.cpp: every file that includes CLI11).
#   Debian's CLI11 (2.1) is header-only and defines its validators as objects in its headers,
#   so every file that includes it compiles all of them: 6 s of CPU at -O3 and 12 s under the
#   sanitizers for the include alone, measured on the project's 2-core machine
#   (docs/performance.md); grouped, that is paid once instead of eight times.
# - manifest: the manifest's files by idea (study/manifest*.cpp, yaml_node.cpp, canonical.cpp).
# - ppo: the agent's files (components/agents/ppo*.cpp), each of which includes Eigen.
# A group's files keep their helpers in named or anonymous namespaces that do not collide. The
# arithmetic is the same compiled either way (no contraction, no fast-math: the goldens hold).
file(GLOB _cli_sources CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/study/cli.cpp"
     "${CMAKE_SOURCE_DIR}/study/cmd_*.cpp")
file(GLOB _manifest_sources CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/study/manifest*.cpp"
     "${CMAKE_SOURCE_DIR}/study/yaml_node.cpp" "${CMAKE_SOURCE_DIR}/study/canonical.cpp")
file(GLOB _ppo_sources CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/components/agents/ppo*.cpp")
set_target_properties(erts_study erts_components PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(${_cli_sources} PROPERTIES UNITY_GROUP cli)
set_source_files_properties(${_manifest_sources} PROPERTIES UNITY_GROUP manifest)
set_source_files_properties(${_ppo_sources} PROPERTIES UNITY_GROUP ppo)

# The checkout's git commit, its code's hash and whether the code had uncommitted changes, fixed
# into the binary at every build (study/build_info.hpp): the provenance each run records, whose
# code hash --reuse and `erts merge` compare. The generated source is rewritten only when one
# of them changed.
find_package(Git QUIET)
set(ERTS_BUILD_INFO "${CMAKE_BINARY_DIR}/generated/build_info.cpp")
add_custom_target(erts_build_info
  COMMAND ${CMAKE_COMMAND} "-DSOURCE_DIR=${CMAKE_SOURCE_DIR}" "-DGIT=${GIT_EXECUTABLE}"
          "-DOUT=${ERTS_BUILD_INFO}" -P "${CMAKE_SOURCE_DIR}/cmake/build_info.cmake"
  BYPRODUCTS "${ERTS_BUILD_INFO}"
  COMMENT "Provenance: the checkout's git commit")
target_sources(erts_study PRIVATE "${ERTS_BUILD_INFO}")
add_dependencies(erts_study erts_build_info)

add_executable(erts study/main.cpp)
target_link_libraries(erts PRIVATE erts_study)
target_compile_definitions(erts PRIVATE ERTS_VERSION="${PROJECT_VERSION}")
set_target_properties(erts PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Tests: tests/<folder>/*_test.cpp, one executable per folder (<folder>_tests), linked to that
# folder's module; ctest still runs every test case as a process of its own (gtest filters).
# One executable a folder, not a file: each links the static libraries once (the links were
# most of a clean build's test targets), and the heavy headers every test includes are
# precompiled once for all of them (ERTS_TEST_PCH: gtest, the json library, Eigen).
enable_testing()
include(GoogleTest)
set(_test_deps_rng erts_rng)
set(_test_deps_envs erts_envs)
set(_test_deps_box2d erts_box2d)
set(_test_deps_nn erts_nn)
set(_test_deps_components erts_components)
set(_test_deps_reports erts_reports)
set(_test_deps_study erts_study)
set(_test_deps_cli erts_study)
set(_test_deps_learn erts_study)
set(_test_deps_soak erts_study)
set(_test_deps_committed erts_study)
set(ERTS_TEST_PCH <gtest/gtest.h> <gmock/gmock.h> <nlohmann/json.hpp> <Eigen/Core> <filesystem>
    <fstream> <functional> <map> <memory> <sstream> <string> <vector>)
set(_pch_target "")
# The folders with the longest tests first (after rng, whose few compile definitions make it the
# one precompiled header every other folder can use: a PCH must not define a macro its users do
# not): ctest -j starts tests in this order on a fresh build (no cost data yet), so the long ones
# start at once and the short ones fill the cores at the end instead of one long test running
# alone last.
set(_test_folders rng soak learn cli study committed components box2d envs nn reports)
if(ERTS_SANITIZE)
  # make test-sanitize runs neither the learn, soak nor committed labels: their executables are
  # not built there (three links of the instrumented libraries saved).
  list(REMOVE_ITEM _test_folders soak learn committed)
endif()
foreach(folder ${_test_folders})
  file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/${folder}/*_test.cpp")
  set(tn ${folder}_tests)
  add_executable(${tn} ${_tests})
  target_link_libraries(${tn} PRIVATE ${_test_deps_${folder}} Eigen3::Eigen GTest::gtest
                        GTest::gtest_main GTest::gmock)
  target_compile_definitions(${tn} PRIVATE
    ERTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ERTS_TESTDATA_DIR="${ERTS_TESTDATA_DIR}"
    ERTS_BINARY="$<TARGET_FILE:erts>")
  # One precompiled header for every test executable (their flags are the same).
  if(_pch_target STREQUAL "")
    target_precompile_headers(${tn} PRIVATE ${ERTS_TEST_PCH})
    set(_pch_target ${tn})
  else()
    target_precompile_headers(${tn} REUSE_FROM ${_pch_target})
  endif()
  # The tests' own code is glue around the libraries, which keep the build type's flags:
  # compiled at -O0, a test file takes about 0.6x the time of -O3 (0.5x of -O1 under the
  # sanitizers), measured on the project's 2-core machine; its results do not depend on it (no
  # contraction, no fast-math).
  target_compile_options(${tn} PRIVATE -O0)
  if(ERTS_SANITIZE)
    # No debug info for the tests' own code under the sanitizers: a report still names the test's
    # functions (the symbols) and gives the libraries' lines (-g1), and the tests compile faster.
    target_compile_options(${tn} PRIVATE -g0)
  endif()
  if(folder MATCHES "^(cli|study|learn|soak|committed)$")
    add_dependencies(${tn} erts)
  endif()
  # Labels: learn (does it learn: make test, not the sanitizers), soak (the fault soak: make
  # test; under the sanitizers it takes 10 minutes of the 2 cores), committed (the committed
  # reports' digests re-run, the README's tour: make test, not the sanitizers), unit (the rest).
  if(folder MATCHES "^(learn|soak|committed)$")
    set(_label ${folder})
  else()
    set(_label unit)
  endif()
  gtest_discover_tests(${tn} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${_label}
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endforeach()
# The executables whose tests count heap allocations (tests/common/alloc_counter.hpp).
target_sources(nn_tests PRIVATE tests/common/alloc_counter.cpp)
target_sources(components_tests PRIVATE tests/common/alloc_counter.cpp)
set_source_files_properties(tests/study/build_info_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "ERTS_CMAKE=\"${CMAKE_COMMAND}\";ERTS_GIT=\"${GIT_EXECUTABLE}\"")

# tests/slurm: the Slurm backend against a real single-node Slurm (label slurm). The daemons are
# a ctest fixture (tests/slurm/slurm-fixture.sh start|stop), so ctest stops them and removes
# their temp directory even when the test fails; without Slurm's binaries the fixture fails
# (scripts/install-deps installs them); ERTS_SKIP_SLURM_TESTS=1 skips on purpose.
set(ERTS_SLURM_FIXTURE_STATE "${CMAKE_BINARY_DIR}/slurm-fixture.state")
add_executable(slurm_backend_test tests/slurm/slurm_backend_test.cpp)
target_link_libraries(slurm_backend_test PRIVATE erts_study GTest::gtest GTest::gtest_main)
# Glue like the other tests: their flags and their precompiled header.
target_precompile_headers(slurm_backend_test REUSE_FROM ${_pch_target})
target_compile_options(slurm_backend_test PRIVATE -O0 $<$<BOOL:${ERTS_SANITIZE}>:-g0>)
target_compile_definitions(slurm_backend_test PRIVATE
  ERTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ERTS_TESTDATA_DIR="${ERTS_TESTDATA_DIR}"
  ERTS_BINARY="$<TARGET_FILE:erts>" ERTS_SLURM_FIXTURE_STATE="${ERTS_SLURM_FIXTURE_STATE}")
add_dependencies(slurm_backend_test erts)
add_test(NAME slurm_fixture_start
  COMMAND ${CMAKE_SOURCE_DIR}/tests/slurm/slurm-fixture.sh start ${ERTS_SLURM_FIXTURE_STATE})
add_test(NAME slurm_fixture_stop
  COMMAND ${CMAKE_SOURCE_DIR}/tests/slurm/slurm-fixture.sh stop ${ERTS_SLURM_FIXTURE_STATE})
add_test(NAME slurm_backend_test COMMAND slurm_backend_test WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(slurm_fixture_start PROPERTIES FIXTURES_SETUP slurm LABELS slurm COST 1001)
set_tests_properties(slurm_fixture_stop PROPERTIES FIXTURES_CLEANUP slurm LABELS slurm)
# COST: the longest test of the sanitizer run (77 s there); ctest -j starts the costliest first
# on a fresh build (the fixture's start before it), so it runs beside the others instead of
# alone after them.
set_tests_properties(slurm_backend_test PROPERTIES FIXTURES_REQUIRED slurm LABELS slurm TIMEOUT 900
                     COST 1000)

# tests/box2d/car_racing_test.cpp decodes Gymnasium's recorded CarRacing frames (PNG).
# tests/reports read the plots they render, tests/committed the plots under docs/
# (tests/reports/png_ink.hpp).
find_package(PNG REQUIRED)
target_link_libraries(box2d_tests PRIVATE PNG::PNG)
target_link_libraries(reports_tests PRIVATE PNG::PNG)
if(TARGET committed_tests)
  target_link_libraries(committed_tests PRIVATE PNG::PNG)
endif()

# tests/box2d/box2d23_interpose_test.cpp also checks the erts executable's dynamic bindings.
add_dependencies(box2d_tests erts)

# Fuzz targets: fuzz/<target>_fuzz.cpp, each defining LLVMFuzzerTestOneInput (fuzz/README.md).
# Every build has each target's replay driver, <target>_fuzz_replay (fuzz/replay_main.cpp, no
# libFuzzer), which ctest runs over fuzz/corpus/<target>/ and fuzz/crashes/<target>/; with
# ERTS_FUZZ (clang) the libFuzzer executables <target>_fuzz too (target `fuzzers`).
file(GLOB _fuzzers CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/fuzz/*_fuzz.cpp")
# The replay driver is compiled once; a target's own code is glue around the libraries (which
# keep the build type's flags), compiled at -O0 like the tests.
add_library(erts_fuzz_replay_main OBJECT fuzz/replay_main.cpp)
target_compile_options(erts_fuzz_replay_main PRIVATE -O0 $<$<BOOL:${ERTS_SANITIZE}>:-g0>)
foreach(f ${_fuzzers})
  get_filename_component(fn ${f} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" ft ${fn})
  add_executable(${fn}_replay ${f} $<TARGET_OBJECTS:erts_fuzz_replay_main>)
  target_link_libraries(${fn}_replay PRIVATE erts_study)
  target_compile_options(${fn}_replay PRIVATE -O0 $<$<BOOL:${ERTS_SANITIZE}>:-g0>)
  target_compile_definitions(${fn}_replay PRIVATE ERTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME fuzz_replay.${ft}
           COMMAND ${fn}_replay ${CMAKE_SOURCE_DIR}/fuzz/corpus/${ft} ${CMAKE_SOURCE_DIR}/fuzz/crashes/${ft})
  set_tests_properties(fuzz_replay.${ft} PROPERTIES LABELS unit)
  if(ERTS_FUZZ)
    add_executable(${fn} ${f})
    target_link_libraries(${fn} PRIVATE erts_study)
    target_link_options(${fn} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${fn} PRIVATE ERTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    set_target_properties(${fn} PROPERTIES EXCLUDE_FROM_ALL ON)
    list(APPEND ERTS_FUZZERS ${fn})
  endif()
endforeach()
if(ERTS_FUZZERS)
  add_custom_target(fuzzers DEPENDS ${ERTS_FUZZERS})
endif()

# Benchmarks: bench/*_bench.cpp (Google Benchmark), built by `make bench`.
file(GLOB _benches CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/bench/*_bench.cpp")
foreach(b ${_benches})
  get_filename_component(bn ${b} NAME_WE)
  add_executable(${bn} ${b})
  target_link_libraries(${bn} PRIVATE erts_study benchmark::benchmark)
  target_compile_definitions(${bn} PRIVATE ERTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ERTS_TESTDATA_DIR="${ERTS_TESTDATA_DIR}")
  set_target_properties(${bn} PROPERTIES EXCLUDE_FROM_ALL ON)
  list(APPEND ERTS_BENCHES ${bn})
endforeach()
if(ERTS_BENCHES)
  add_custom_target(benches DEPENDS ${ERTS_BENCHES})
endif()
