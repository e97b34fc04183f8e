# Configured by run_findcholmod_missing.cmake with every search confined to an empty root, so that
# FindCHOLMOD fails the way it would on a machine without libsuitesparse-dev.
cmake_minimum_required(VERSION 3.21)
project(findcholmod_missing NONE)
list(APPEND CMAKE_MODULE_PATH "${FULCRUM_SOURCE_DIR}/cmake")
find_package(CHOLMOD REQUIRED)
