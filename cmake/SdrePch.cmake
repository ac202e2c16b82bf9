# Precompiled headers for the targets with many translation units (issue 24, item 10).
#
# Almost every file of sdre includes Eigen/Dense through its own headers, and every test file gtest,
# gmock and Eigen; GCC reads and checks those headers again for each file (about a quarter of a
# core file's compile time, more of a test file's). One precompiled header per target reads them
# once. Only headers of other projects go in (CMake marks the header a system header, which would
# hide this project's own warnings), and only headers nearly every file of the target includes
# anyway (through Eigen/Dense: <cmath>, <complex>, <vector>, <string>, ...): a file that includes
# Eigen compiles to the same object, byte for byte; one of the few that do not (src/sim/cost.cpp)
# may emit its own weak copy of a standard-library function such as std::string::append.
#
# One header per target, not one shared through REUSE_FROM: GCC and clang take a precompiled
# header only when it was built with the same macros that the header tests (the tests' target has
# GTEST_HAS_PTHREAD, the io layer FMT_SHARED, ...) and the same -fPIC or -fPIE; GCC falls back to
# the text with -Winvalid-pch's warning, clang stops with an error. Targets of one or two files
# (examples, benchmarks, tools, the fuzz targets) get none: building the header would cost more
# than it saves.
#
# With ccache (scripts/ccache_env.sh) a precompiled header needs sloppiness pch_defines,time_macros
# (ccache cannot see the macros or __DATE__ inside a .gch) and, for clang, -fno-pch-timestamp; both
# are set here and there. GCC's header comes in through -include with its full path, which ccache
# takes without -fpch-preprocess. SDRE_PRECOMPILE_HEADERS=OFF builds without them (the bits are the
# same either way: a precompiled header changes how the text is read, not what it means).
option(SDRE_PRECOMPILE_HEADERS "Precompile the headers of other projects (Eigen, gtest, ...) per target" ON)

# sdre_precompile(TARGET HEADER...): TARGET compiles with HEADERs precompiled.
function(sdre_precompile target)
  if(NOT SDRE_PRECOMPILE_HEADERS)
    return()
  endif()
  set(_headers)
  foreach(_h IN LISTS ARGN)
    list(APPEND _headers "<${_h}>")
  endforeach()
  target_precompile_headers(${target} PRIVATE ${_headers})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # Without it clang writes the build time into the .pch and ccache never reuses it.
    target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:SHELL:-Xclang -fno-pch-timestamp>)
  endif()
endfunction()
