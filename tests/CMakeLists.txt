find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
include(GoogleTest)
if(SDRE_TESTS_SUBSET STREQUAL "all")
  file(GLOB_RECURSE SDRE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
elseif(SDRE_TESTS_SUBSET STREQUAL "threads")
  # The code that runs threads: simulations on several threads, the sweep's workers (library and
  # tool), one gnuplot per core.
  set(SDRE_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim/threads_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/sweep_test.cpp
      ${CMAKE_CURRENT_SOURCE_DIR}/apps/sweep_cli_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/plot_test.cpp)
else()
  message(FATAL_ERROR "SDRE_TESTS_SUBSET must be all or threads, not '${SDRE_TESTS_SUBSET}'")
endif()
add_executable(sdre_tests ${SDRE_TEST_SOURCES})
target_link_libraries(sdre_tests PRIVATE sdre GTest::gtest GTest::gmock GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt
  Threads::Threads)
# src/ for white-box tests of private pieces (the ordered QZ under the pencil solver).
target_include_directories(sdre_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(sdre_tests PRIVATE
  SDRE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SDRE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  SDRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SDRE_CLI_PATH="$<TARGET_FILE:sdre_cli>")
add_dependencies(sdre_tests sdre_cli)
# gtest, gmock and Eigen read once for the 43 files (cmake/SdrePch.cmake).
sdre_precompile(sdre_tests gtest/gtest.h gmock/gmock.h Eigen/Dense vector string)
gtest_discover_tests(sdre_tests DISCOVERY_TIMEOUT 60)

# CAREX verification against SLICOT (tests/linalg/carex_test.cpp). Without SLICOT the test file
# registers one skipped test.
if(SDRE_HAVE_SLICOT)
  target_link_libraries(sdre_tests PRIVATE sdre_slicot_peer)
  target_compile_definitions(sdre_tests PRIVATE SDRE_HAVE_SLICOT=1)
endif()

# sdre sweep: the same files on 1 and 2 threads and under mpirun -n 2 (tests/sweep/).
find_program(SDRE_MPIRUN NAMES mpirun mpiexec)
if(NOT SDRE_MPIRUN)
  set(SDRE_MPIRUN none)
endif()
add_test(NAME Sweep.ThreadsAndRanksGiveTheSameFiles
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/threads_and_ranks.sh $<TARGET_FILE:sdre_cli>
                 ${PROJECT_SOURCE_DIR}/scenarios/paper.toml ${SDRE_MPIRUN} ${SDRE_HAVE_MPI})
set_tests_properties(Sweep.ThreadsAndRanksGiveTheSameFiles PROPERTIES TIMEOUT 300)

if(NOT SDRE_TESTS_SUBSET STREQUAL "all")
  return()
endif()

# No heap allocation inside the integration of the SDRE, uncontrolled and known_b paper rows
# (tests/allocations/paper_rows_allocations.cpp): its own executable, since it replaces the global
# operator new / delete and malloc; not under the sanitizers, whose runtimes own those.
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_executable(sdre_allocation_tests allocations/paper_rows_allocations.cpp)
  target_link_libraries(sdre_allocation_tests PRIVATE sdre GTest::gtest GTest::gtest_main)
  gtest_discover_tests(sdre_allocation_tests DISCOVERY_TIMEOUT 60)
endif()

# The bad-input reproducers that keep their contract (tests/reproducers/README.md), replayed
# against the built tool with the contract's time and memory limits; not under the sanitizers,
# whose overhead and address-space reservations would break both limits.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_test(NAME Reproducers.Fixed
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/replay_reproducers.py
                   $<TARGET_FILE:sdre_cli> ${CMAKE_CURRENT_SOURCE_DIR}/reproducers --fixed)
  set_tests_properties(Reproducers.Fixed PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # The replay's limit rule and tests/reproducers/LIMITS (tests/reproducers/limits_test.py).
  add_test(NAME Reproducers.LimitRule COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reproducers/limits_test.py)
endif()

# Other projects' CARE test cases (tests/data/external_care/README.md), every method of `sdre care`
# judged against a 40-digit reference (tools/reference/care_judge.py); Debian's python3, which has
# python3-numpy and python3-mpmath (scripts/deps.sh). Up to n = 12 here (under 10 s); the larger
# ones (n = 21 .. 100) take minutes in mpmath and are judged by hand with the same command.
if(EXISTS /usr/bin/python3 AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(_external ${CMAKE_CURRENT_SOURCE_DIR}/data/external_care)
  add_test(NAME ExternalCare.EveryMethodJudged
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/reference/care_judge.py $<TARGET_FILE:sdre_cli>
                   --max-n 12 ${_external}/scipy ${_external}/others ${_external}/converted)
  set_tests_properties(ExternalCare.EveryMethodJudged PROPERTIES TIMEOUT 300)
  # The judge itself, on answers whose verdict is known (a stand-in sdre; tests/peer/care_judge_test.py).
  add_test(NAME ExternalCare.JudgeFailsBadAnswers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer/care_judge_test.py)
  set_tests_properties(ExternalCare.JudgeFailsBadAnswers PROPERTIES TIMEOUT 300)
endif()

# Every shipped scenario's results, Table I and every shipped sweep, bit for bit against the
# digest generated from main before issue 24 (scripts/golden_outputs.py says what is kept). Bits
# depend on the compiler and its flags: the digest is GCC's Release build, so the test exists
# only there (the sanitizer trees are clang).
if(Python3_FOUND AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release"
   AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_test(NAME Golden.ShippedOutputsBitForBit
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/golden_outputs.py check
                   $<TARGET_FILE:sdre_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/golden_outputs.json)
  set_tests_properties(Golden.ShippedOutputsBitForBit PROPERTIES TIMEOUT 1800)
endif()

# The toy controller (control/toy_controller.cpp): a controller added as docs/architecture.md says,
# one file with its registration line, linked (not compiled again) with the tool's objects into
# sdre_toy and with python/src's into a module in python_toy/ (python/CMakeLists.txt); the test
# runs it through `sdre run`, `sdre sweep` and sdre.simulate against the closed-form cost.
add_library(sdre_toy_controller OBJECT control/toy_controller.cpp)
target_link_libraries(sdre_toy_controller PRIVATE sdre)
set_target_properties(sdre_toy_controller PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_executable(sdre_toy ${PROJECT_SOURCE_DIR}/apps/sdre/main.cpp $<TARGET_OBJECTS:sdre_toy_controller>)
target_link_libraries(sdre_toy PRIVATE sdre_cli_commands)
if(EXISTS /usr/bin/python3)
  set(_toy_env "SDRE_TOY_CLI=$<TARGET_FILE:sdre_toy>")
  if(SDRE_BUILD_PYTHON)
    list(APPEND _toy_env "SDRE_TOY_PYTHONPATH=${PROJECT_BINARY_DIR}/python_toy")
  endif()
  add_test(NAME Toy.ControllerThroughRunSweepAndPython
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/control/toy_controller_test.py)
  set_tests_properties(Toy.ControllerThroughRunSweepAndPython PROPERTIES TIMEOUT 300 ENVIRONMENT "${_toy_env}")
endif()
