cmake_minimum_required(VERSION 3.25)
project(soilpen VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SOILPEN_BUILD_TESTS "Build the test suite" ON)
option(SOILPEN_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SOILPEN_WITH_MPI "soilpen reliability splits its samples over MPI ranks (OpenMPI)" OFF)
option(SOILPEN_WITH_PYTHON "Build the soilpen Python module (pybind11) into build/python" OFF)
option(SOILPEN_BUILD_FUZZ "Build the libFuzzer targets fuzz/fuzz_*.cpp (clang; see tools/fuzz)" OFF)

find_package(SUNDIALS REQUIRED COMPONENTS cvode arkode nvecserial)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(GSL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)

set(SOILPEN_WARNINGS -Wall -Wextra -Wpedantic)

# The subsystems, bottom layer first (include/soilpen/<subsystem>/ mirrored by src/ and tests/).
set(SOILPEN_SUBSYSTEMS numerics io soil body penetration flight fitting diagnosis reliability)

# The library: every physics and I/O piece; the CLI and tests link against it. src/ is its
# private include root (numerics/ode.hpp, numerics/roots.hpp, ...).
set(SOILPEN_LIB_SOURCES)
foreach(subsystem ${SOILPEN_SUBSYSTEMS})
  file(GLOB subsystem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${subsystem}/*.cpp)
  list(APPEND SOILPEN_LIB_SOURCES ${subsystem_sources})
endforeach()
add_library(soilpen_core STATIC ${SOILPEN_LIB_SOURCES})
target_include_directories(soilpen_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(soilpen_core PRIVATE ${SOILPEN_WARNINGS})
target_compile_definitions(soilpen_core PUBLIC SOILPEN_VERSION="${PROJECT_VERSION}"
                                              SOILPEN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(soilpen_core
  PUBLIC SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
         Eigen3::Eigen NLopt::nlopt GSL::gsl tomlplusplus::tomlplusplus
         nlohmann_json::nlohmann_json fmt::fmt)

if(SOILPEN_WITH_PYTHON)
  # The module links the static library into a shared object. -fno-semantic-interposition:
  # position-independent code otherwise lets GCC assume any exported function may be
  # replaced at load time, so it neither inlines nor specialises calls between the
  # library's own functions (tools/instructions counted ~7 % more per rigid solve); nothing
  # here is meant to be interposed.
  set_target_properties(soilpen_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(soilpen_core PRIVATE -fno-semantic-interposition)
endif()

if(SOILPEN_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(soilpen_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(soilpen_core PRIVATE SOILPEN_WITH_MPI)
endif()

file(GLOB SOILPEN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(soilpen ${SOILPEN_CLI_SOURCES})
target_compile_options(soilpen PRIVATE ${SOILPEN_WARNINGS})
target_link_libraries(soilpen PRIVATE soilpen_core CLI11::CLI11)

if(SOILPEN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  set(SOILPEN_TEST_SOURCES)
  foreach(subsystem ${SOILPEN_SUBSYSTEMS} cli)
    file(GLOB subsystem_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${subsystem}/*.cpp)
    list(APPEND SOILPEN_TEST_SOURCES ${subsystem_tests})
  endforeach()
  # tests/truth/: an independent straight-path model written from the physics alone (no
  # soilpen header, not linked to soilpen_core), the truth the tests compare soilpen with and
  # the hidden-effect suite draws its data from.
  add_library(soilpen_truth STATIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/truth/truth.cpp)
  target_include_directories(soilpen_truth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/truth)
  target_compile_options(soilpen_truth PRIVATE ${SOILPEN_WARNINGS})
  file(GLOB truth_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/truth/test_*.cpp)
  list(APPEND SOILPEN_TEST_SOURCES ${truth_tests})
  add_executable(soilpen_tests ${SOILPEN_TEST_SOURCES})
  # tests/support/: the shared fixtures; src/: the private numerics some tests exercise.
  target_include_directories(soilpen_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/support
                                                   ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # The test programs' own code is set-up and assertions: it is compiled at -O1 with its
  # common headers precompiled, which halves its share of the build (measured per file:
  # 10.9 s at -O3, 6.9 s at -O1, 5.4 s with the precompiled headers), while soilpen_core and
  # soilpen_truth, which do the work, keep the build type's optimisation. Without -ffast-math
  # and FMA contraction the level changes no floating-point result. Release builds only: the
  # sanitizer build (RelWithDebInfo) with them failed NoseCoarse.* and the tests built on the
  # coarse pieces, which pass there without them (cause not yet found).
  set(SOILPEN_TEST_OPTIMISATION)
  set(SOILPEN_TEST_HEADERS)
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    set(SOILPEN_TEST_OPTIMISATION -O1)
    set(SOILPEN_TEST_HEADERS <gtest/gtest.h> <nlohmann/json.hpp> <fmt/format.h> <algorithm>
                             <cmath> <filesystem> <functional> <map> <memory> <optional>
                             <string> <vector>)
  endif()
  target_compile_options(soilpen_tests PRIVATE ${SOILPEN_WARNINGS} ${SOILPEN_TEST_OPTIMISATION})
  if(SOILPEN_TEST_HEADERS)
    target_precompile_headers(soilpen_tests PRIVATE ${SOILPEN_TEST_HEADERS})
  endif()
  target_compile_definitions(soilpen_tests PRIVATE
    SOILPEN_CLI_PATH="$<TARGET_FILE:soilpen>")
  target_link_libraries(soilpen_tests PRIVATE soilpen_core soilpen_truth GTest::gtest GTest::gtest_main)
  add_dependencies(soilpen_tests soilpen)
  # The law cache of the tests (and of the CLI runs they spawn) goes into the build tree,
  # not the user's ~/.cache.
  set(SOILPEN_TEST_ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/test-cache")
  gtest_discover_tests(soilpen_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${SOILPEN_TEST_ENVIRONMENT}")
  # Examples as tests: every `console` block of the README and of the user guide is run with
  # this build's soilpen and its output matched (tools/doc_examples), so the docs cannot rot.
  file(GLOB SOILPEN_DOC_PAGES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/docs/guide/*.md)
  list(PREPEND SOILPEN_DOC_PAGES ${CMAKE_CURRENT_SOURCE_DIR}/README.md)
  # The Python guide's examples are Python: they run as Python.example.* (docs/examples/).
  list(FILTER SOILPEN_DOC_PAGES EXCLUDE REGEX "/python\\.md$")
  foreach(page ${SOILPEN_DOC_PAGES})
    get_filename_component(page_name ${page} NAME_WE)
    add_test(NAME DocExamples.${page_name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/doc_examples $<TARGET_FILE:soilpen> ${page}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(DocExamples.${page_name} PROPERTIES
                         ENVIRONMENT "${SOILPEN_TEST_ENVIRONMENT}" TIMEOUT 600)
  endforeach()
  # The hidden-effect suite of `diagnose` (tests/hidden): minutes, not seconds, so it carries
  # the label `long` (`ctest -LE long` skips it; the sanitizer pass of tools/check does).
  file(GLOB SOILPEN_HIDDEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/hidden/*.cpp)
  if(SOILPEN_HIDDEN_SOURCES)
    add_executable(soilpen_hidden_tests ${SOILPEN_HIDDEN_SOURCES})
    target_include_directories(soilpen_hidden_tests PRIVATE
                               ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
    target_compile_options(soilpen_hidden_tests PRIVATE ${SOILPEN_WARNINGS}
                                                        ${SOILPEN_TEST_OPTIMISATION})
    if(SOILPEN_TEST_HEADERS)
      target_precompile_headers(soilpen_hidden_tests PRIVATE ${SOILPEN_TEST_HEADERS})
    endif()
    target_link_libraries(soilpen_hidden_tests PRIVATE soilpen_core soilpen_truth GTest::gtest
                                                       GTest::gtest_main)
    gtest_discover_tests(soilpen_hidden_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long TIMEOUT 900
                                                         ENVIRONMENT "${SOILPEN_TEST_ENVIRONMENT}")
  endif()
endif()

if(SOILPEN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB SOILPEN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(SOILPEN_BENCH_SOURCES)
    add_executable(soilpen_bench ${SOILPEN_BENCH_SOURCES})
    target_compile_options(soilpen_bench PRIVATE ${SOILPEN_WARNINGS})
    target_compile_definitions(soilpen_bench PRIVATE SOILPEN_CLI_PATH="$<TARGET_FILE:soilpen>")
    target_include_directories(soilpen_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
    target_link_libraries(soilpen_bench PRIVATE soilpen_core benchmark::benchmark)
  endif()
  # The solve loop that tools/instructions runs under callgrind (instructions per solve).
  add_executable(soilpen_solve_loop ${CMAKE_CURRENT_SOURCE_DIR}/bench/count/solve_loop.cpp)
  target_compile_options(soilpen_solve_loop PRIVATE ${SOILPEN_WARNINGS})
  target_link_libraries(soilpen_solve_loop PRIVATE soilpen_core)
  if(SOILPEN_BUILD_TESTS)
    # Keeps the loop runnable (tools/instructions is not part of the suite): one solve of
    # each nose, with the depths of BM_Solve1D/45 and BM_Solve1DWithCap/45 (the default cap).
    add_test(NAME SolveLoop.Rigid COMMAND soilpen_solve_loop rigid 45 1
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    add_test(NAME SolveLoop.Cap COMMAND soilpen_solve_loop cap 45 1
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(SolveLoop.Rigid PROPERTIES PASS_REGULAR_EXPRESSION
                         "^steps [0-9]+ depth_m 0\\.36[0-9]+")
    set_tests_properties(SolveLoop.Cap PROPERTIES PASS_REGULAR_EXPRESSION
                         "^steps [0-9]+ depth_m 0\\.24[0-9]+")
  endif()
endif()

# libFuzzer targets, one per reader (tools/fuzz configures build-fuzz/ with clang and
# -fsanitize=fuzzer-no-link,address,undefined for everything; the targets link the fuzzer).
if(SOILPEN_BUILD_FUZZ)
  file(GLOB SOILPEN_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(source ${SOILPEN_FUZZ_SOURCES})
    get_filename_component(target ${source} NAME_WE)
    add_executable(${target} ${source})
    target_compile_options(${target} PRIVATE ${SOILPEN_WARNINGS})
    target_link_libraries(${target} PRIVATE soilpen_core)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The Python module: build/python/soilpen/ holds the package (import with
# PYTHONPATH=build/python), and `cmake --install` puts it under the prefix's site folder.
# Debian's python3 (/usr/bin/python3) is the interpreter, where python3-openturns lives.
if(SOILPEN_WITH_PYTHON)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(soilpen_python ${CMAKE_CURRENT_SOURCE_DIR}/python/src/module.cpp)
  target_compile_options(soilpen_python PRIVATE ${SOILPEN_WARNINGS})
  target_link_libraries(soilpen_python PRIVATE soilpen_core)
  set(SOILPEN_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR}/python/soilpen)
  set_target_properties(soilpen_python PROPERTIES OUTPUT_NAME _soilpen
                        LIBRARY_OUTPUT_DIRECTORY ${SOILPEN_PYTHON_DIR})
  file(GLOB SOILPEN_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/soilpen/*.py)
  foreach(source ${SOILPEN_PYTHON_SOURCES})
    get_filename_component(name ${source} NAME)
    add_custom_command(TARGET soilpen_python POST_BUILD
                       COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${SOILPEN_PYTHON_DIR}/${name})
  endforeach()
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
                  "import sysconfig; print(sysconfig.get_path('purelib', vars={'base': '', 'platbase': ''}).lstrip('/'))"
                  OUTPUT_VARIABLE SOILPEN_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
  install(TARGETS soilpen_python LIBRARY DESTINATION ${SOILPEN_PYTHON_SITE}/soilpen)
  install(FILES ${SOILPEN_PYTHON_SOURCES} DESTINATION ${SOILPEN_PYTHON_SITE}/soilpen)
  if(SOILPEN_BUILD_TESTS)
    # The Python tests (pytest) and the examples under docs/examples/, with this build's module.
    add_test(NAME Python.pytest
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/tests
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    file(GLOB SOILPEN_PYTHON_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/docs/examples/*.py)
    set(SOILPEN_PYTHON_TESTS Python.pytest)
    foreach(example ${SOILPEN_PYTHON_EXAMPLES})
      get_filename_component(name ${example} NAME_WE)
      add_test(NAME Python.example.${name} COMMAND ${Python3_EXECUTABLE} ${example}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      list(APPEND SOILPEN_PYTHON_TESTS Python.example.${name})
    endforeach()
    set_tests_properties(${SOILPEN_PYTHON_TESTS} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}/python;SOILPEN_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};SOILPEN_CLI=$<TARGET_FILE:soilpen>;${SOILPEN_TEST_ENVIRONMENT}"
      TIMEOUT 900)
  endif()
endif()
