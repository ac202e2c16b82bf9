# The Python module sdre: python/sdre/ (pure Python) and sdre._sdre (pybind11, python/src/), laid
# out in ${PROJECT_BINARY_DIR}/python/sdre, so that PYTHONPATH=build/python python3 -c "import sdre"
# works after the build; `cmake --install build --component python` copies that package into the
# site-packages of the python3 on PATH (an active virtual environment's) or into
# $SDRE_PYTHON_SITE when it is set.
#
# Debian's python3 has python3-numpy; another python3 first on PATH (pyenv) may not, so /usr/bin/python3
# is preferred unless Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(SDRE_PYTHON_PACKAGE ${PROJECT_BINARY_DIR}/python/sdre)
# pybind11_add_module links with -flto unless CMAKE_INTERPROCEDURAL_OPTIMIZATION is set: the link then
# compiles the binding files a second time, in about ten LTO partitions, for binding code whose
# speed nobody measures (the numbers are computed in libsdre_core.a and libsdre_io.a, which are not
# LTO objects either way, so the bits are the same). -DCMAKE_INTERPROCEDURAL_OPTIMIZATION=ON gives it back.
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()
# The module's objects once, for sdre._sdre and for the toy-controller test's module (tests/).
add_library(sdre_python_objects OBJECT src/module.cpp src/linalg.cpp src/models.cpp src/simulation.cpp src/sweep.cpp src/learn.cpp)
target_link_libraries(sdre_python_objects PUBLIC pybind11::module sdre_io)
set_target_properties(sdre_python_objects PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
# src/ for detail/checks.hpp: sdre.Model checks Q and R with the scenario reader's own functions.
target_include_directories(sdre_python_objects PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src)
target_compile_options(sdre_python_objects PRIVATE -Wall -Wextra)
sdre_precompile(sdre_python_objects pybind11/pybind11.h Eigen/Dense vector string)
pybind11_add_module(sdre_python MODULE $<TARGET_OBJECTS:sdre_python_objects>)
target_link_libraries(sdre_python PRIVATE sdre_io)
set_target_properties(sdre_python PROPERTIES OUTPUT_NAME _sdre LIBRARY_OUTPUT_DIRECTORY ${SDRE_PYTHON_PACKAGE})

# The pure-Python files, copied next to the module at build time (edits reach the build tree).
set(SDRE_PYTHON_FILES __init__.py __init__.pyi py.typed)
set(_copied)
foreach(f IN LISTS SDRE_PYTHON_FILES)
  add_custom_command(OUTPUT ${SDRE_PYTHON_PACKAGE}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/sdre/${f} ${SDRE_PYTHON_PACKAGE}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sdre/${f} VERBATIM)
  list(APPEND _copied ${SDRE_PYTHON_PACKAGE}/${f})
endforeach()
add_custom_target(sdre_python_files ALL DEPENDS ${_copied})
add_dependencies(sdre_python sdre_python_files)

install(CODE "
  if(DEFINED ENV{SDRE_PYTHON_SITE})
    set(_site \"\$ENV{SDRE_PYTHON_SITE}\")
  else()
    execute_process(COMMAND python3 -c \"import sysconfig; print(sysconfig.get_path('platlib'))\"
                    OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0 OR _site STREQUAL \"\")
      message(FATAL_ERROR \"sdre: could not ask python3 for its site-packages; set SDRE_PYTHON_SITE\")
    endif()
  endif()
  message(STATUS \"sdre: installing the Python package into \${_site}/sdre\")
  file(INSTALL \"${SDRE_PYTHON_PACKAGE}\" DESTINATION \"\${_site}\" PATTERN __pycache__ EXCLUDE)
" COMPONENT python EXCLUDE_FROM_ALL)

if(SDRE_BUILD_TESTS)
  # pytest (Debian python3-pytest) on python/tests, against the module in the build tree and the
  # tool next to it.
  add_test(NAME Python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.pytest PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SDRE_CLI=$<TARGET_FILE:sdre_cli>;SDRE_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
endif()

# The toy-controller test's module (tests/control/toy_controller.cpp, tests/CMakeLists.txt): the
# objects of sdre._sdre plus the toy's, as the package sdre in python_toy/.
if(TARGET sdre_toy_controller)
  set(_toy ${PROJECT_BINARY_DIR}/python_toy/sdre)
  pybind11_add_module(sdre_python_toy MODULE $<TARGET_OBJECTS:sdre_python_objects> $<TARGET_OBJECTS:sdre_toy_controller>)
  target_link_libraries(sdre_python_toy PRIVATE sdre_io)
  set_target_properties(sdre_python_toy PROPERTIES OUTPUT_NAME _sdre LIBRARY_OUTPUT_DIRECTORY ${_toy})
  foreach(f IN LISTS SDRE_PYTHON_FILES)
    configure_file(sdre/${f} ${_toy}/${f} COPYONLY)
  endforeach()
endif()
