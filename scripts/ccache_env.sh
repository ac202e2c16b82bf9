# Sourced by the build scripts: compile through ccache when it is installed (scripts/deps.sh installs
# it), with paths under the checkout rewritten to relative ones (CCACHE_BASEDIR) and the build
# directory left out of the hash (CCACHE_NOHASHDIR: the -g1 line tables of the sanitizer trees would
# otherwise put it there), so that a second clone of the same commits, anywhere on the machine, reuses
# the objects of the first. Read by CMake at the first configure of a build tree only; a tree
# configured before keeps what it has. SDRE_NO_CCACHE=1 turns it off.
# The precompiled headers (cmake/SdrePch.cmake) are cached only with sloppiness pch_defines,time_macros
# (ccache cannot see the macros or __DATE__ inside a .gch/.pch) and include_file_mtime/ctime (a header
# precompiled a moment before its first use would otherwise turn caching off for that compile).
if [ -z "${SDRE_NO_CCACHE:-}" ] && command -v ccache >/dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  export CMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER:-ccache}
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root}
  export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
  export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}
fi
