find_package(benchmark REQUIRED)
file(GLOB SDRE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(src ${SDRE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "care_benchmark" AND NOT SDRE_HAVE_SLICOT)
    continue()  # it times SLICOT's SB02MD beside SolveCare
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sdre benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE SDRE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  if(name STREQUAL "care_benchmark")
    target_link_libraries(${name} PRIVATE sdre_slicot_peer)
    target_compile_definitions(${name} PRIVATE SDRE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  endif()
  if(name STREQUAL "reorder_benchmark")
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the Schur/QZ internals it times
  endif()
endforeach()

# The guard against slowdowns (scripts/bench.sh): each benchmark's median CPU time as a ratio to
# BM_Baseline of the same run, against benchmarks/expected.json with a 1.5x margin. Serial, so the
# other tests do not load the machine under it; it skips (exit 77, with the reason) in a tree that
# is not a Release build without sanitizers. ctest -L bench runs it alone; ctest -LE bench leaves
# it out.
if(SDRE_HAVE_SLICOT AND SDRE_BUILD_TESTS)  # care_benchmark needs SLICOT
  add_test(NAME Bench.RatiosWithinExpected
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench.sh --build ${CMAKE_BINARY_DIR}
                   --check ${CMAKE_CURRENT_SOURCE_DIR}/expected.json)
  set_tests_properties(Bench.RatiosWithinExpected PROPERTIES LABELS bench RUN_SERIAL TRUE TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endif()
