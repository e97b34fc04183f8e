# FindCHOLMOD
# -----------
# Provides the imported target SuiteSparse::CHOLMOD.
#
# 1. A CMake config package (SuiteSparse >= 7 installs CHOLMODConfig.cmake) is preferred.
# 2. Otherwise the target is created from headers and libraries, as Debian 12's SuiteSparse 5.12
#    (package libsuitesparse-dev) ships no CMake files.
#
# Result variables: CHOLMOD_FOUND, CHOLMOD_INCLUDE_DIR, CHOLMOD_LIBRARY, CHOLMOD_VERSION.
# Hints: CHOLMOD_ROOT (searched first).

include(FindPackageHandleStandardArgs)

if(NOT TARGET SuiteSparse::CHOLMOD)
  find_package(CHOLMOD CONFIG QUIET)
endif()

if(TARGET SuiteSparse::CHOLMOD AND NOT CHOLMOD_INCLUDE_DIR)
  set(CHOLMOD_FOUND TRUE)
  set(CHOLMOD_LIBRARY SuiteSparse::CHOLMOD)
  get_target_property(CHOLMOD_INCLUDE_DIR SuiteSparse::CHOLMOD INTERFACE_INCLUDE_DIRECTORIES)
  find_package_handle_standard_args(CHOLMOD REQUIRED_VARS CHOLMOD_LIBRARY CONFIG_MODE)
  return()
endif()

find_path(CHOLMOD_INCLUDE_DIR NAMES cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY NAMES cholmod)
find_library(CHOLMOD_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)

if(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h")
  file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h" _cholmod_version_lines
       REGEX "#define CHOLMOD_(MAIN|SUB)_VERSION[ \t]+[0-9]+")
  string(REGEX REPLACE ".*CHOLMOD_MAIN_VERSION[ \t]+([0-9]+).*" "\\1" _cholmod_major "${_cholmod_version_lines}")
  string(REGEX REPLACE ".*CHOLMOD_SUB_VERSION[ \t]+([0-9]+).*" "\\1" _cholmod_minor "${_cholmod_version_lines}")
  set(CHOLMOD_VERSION "${_cholmod_major}.${_cholmod_minor}")
endif()

find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR
  VERSION_VAR CHOLMOD_VERSION
  REASON_FAILURE_MESSAGE "fulcrum's fem module needs CHOLMOD from SuiteSparse. On Debian or Ubuntu install it with: apt-get install libsuitesparse-dev (or pass -DCHOLMOD_ROOT=<prefix>)")

if(CHOLMOD_FOUND AND NOT TARGET SuiteSparse::CHOLMOD)
  add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
  if(CHOLMOD_SUITESPARSECONFIG_LIBRARY)
    set_property(TARGET SuiteSparse::CHOLMOD APPEND PROPERTY
      INTERFACE_LINK_LIBRARIES "${CHOLMOD_SUITESPARSECONFIG_LIBRARY}")
  endif()
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY CHOLMOD_SUITESPARSECONFIG_LIBRARY)
