cmake_minimum_required(VERSION 3.21)
# The one version source: everything else (version.hpp, the package version file, fulcrum.pc) is
# generated from it.
project(fulcrum VERSION 0.1.0 DESCRIPTION "Generic algorithms for robot-assisted minimally invasive surgery" LANGUAGES CXX)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(FULCRUM_BUILD_TESTS "Build fulcrum's tests" ${PROJECT_IS_TOP_LEVEL})
option(FULCRUM_BUILD_BENCHMARKS "Build fulcrum's benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(FULCRUM_BUILD_EXAMPLES "Build fulcrum's examples" ${PROJECT_IS_TOP_LEVEL})
option(FULCRUM_INSTALL "Generate fulcrum's install and export rules" ${PROJECT_IS_TOP_LEVEL})
# The Python package (python/, pybind11 and NumPy against Debian's /usr/bin/python3): ON when fulcrum is
# the top-level project and pybind11 is found.
# (The probe looks for the header only: loading pybind11's package would search for a Python itself.)
set(FULCRUM_PYTHON_DEFAULT OFF)
if(PROJECT_IS_TOP_LEVEL)
  find_path(FULCRUM_PYBIND11_INCLUDE pybind11/pybind11.h)
  if(FULCRUM_PYBIND11_INCLUDE)
    set(FULCRUM_PYTHON_DEFAULT ON)
  endif()
endif()
option(FULCRUM_BUILD_PYTHON "Build the Python package fulcrum (needs pybind11 and NumPy)" ${FULCRUM_PYTHON_DEFAULT})
option(FULCRUM_WARNINGS_AS_ERRORS "Treat warnings in fulcrum's own tests, examples and benchmarks as errors" OFF)

include(GNUInstallDirs)

# Outside packages. fulcrum's own tests, examples and benchmarks use every module, so for them each
# package is REQUIRED; a parent project (add_subdirectory, FULCRUM_BUILD_* off) gets the modules whose
# packages are present and a message for each one left out — fulcrum::core and fulcrum::kinematics need
# only Eigen.
if(FULCRUM_BUILD_TESTS OR FULCRUM_BUILD_EXAMPLES OR FULCRUM_BUILD_BENCHMARKS)
  set(fulcrum_required REQUIRED)
else()
  set(fulcrum_required QUIET)
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The fem module's sparse LDLᵀ.
find_package(CHOLMOD ${fulcrum_required})
# fem's multi-rate simulation runs its deformation loop on a std::thread; so do the MXT client's pacing
# and the simulated controller.
find_package(Threads ${fulcrum_required})
# The io module's JSON layer (system configuration, task files, knowledge bases): Debian's
# nlohmann-json3-dev, header-only.
find_package(nlohmann_json 3 ${fulcrum_required})
# The teleoperation link's authenticated encryption (ChaCha20-Poly1305): Debian's libsodium-dev.
# Only the `net` module needs it.
find_package(PkgConfig ${fulcrum_required})
if(PkgConfig_FOUND)
  pkg_check_modules(SODIUM ${fulcrum_required} IMPORTED_TARGET GLOBAL libsodium)
endif()
# The stereo endoscope's calibration files (ROS camera_info YAML): Debian's libyaml-cpp-dev. Only the
# `drivers` module needs it.
find_package(yaml-cpp ${fulcrum_required})

# ---------------------------------------------------------------------------------------------------
# Generated headers
set(FULCRUM_GENERATED_INCLUDE_DIR "${PROJECT_BINARY_DIR}/generated/include")
configure_file(cmake/version.hpp.in "${FULCRUM_GENERATED_INCLUDE_DIR}/fulcrum/core/version.hpp" @ONLY)

# ---------------------------------------------------------------------------------------------------
# One INTERFACE target per module, linking what its headers include (scripts/module_graph.py --check,
# CTest docs.module_graph, keeps the two equal; the graph is drawn in docs/index.md).
set(FULCRUM_MODULES core kinematics trajectory fem io task skill vision haptics net drivers sim)
set(fulcrum_deps_core Eigen3::Eigen)
set(fulcrum_deps_kinematics fulcrum_core)
set(fulcrum_deps_trajectory fulcrum_core)
set(fulcrum_deps_fem fulcrum_core SuiteSparse::CHOLMOD Threads::Threads)
set(fulcrum_deps_io fulcrum_core fulcrum_kinematics nlohmann_json::nlohmann_json)
set(fulcrum_deps_task fulcrum_core fulcrum_io)
set(fulcrum_deps_skill fulcrum_task fulcrum_trajectory fulcrum_kinematics fulcrum_io)
set(fulcrum_deps_vision fulcrum_core fulcrum_kinematics)
set(fulcrum_deps_haptics fulcrum_core)
set(fulcrum_deps_net fulcrum_core PkgConfig::SODIUM)
set(fulcrum_deps_drivers fulcrum_core fulcrum_kinematics fulcrum_vision fulcrum_net yaml-cpp Threads::Threads)
# Simulations and test doubles: a leaf no library module includes (scripts/module_graph.py checks it).
set(fulcrum_deps_sim fulcrum_core fulcrum_kinematics fulcrum_io fulcrum_skill fulcrum_vision fulcrum_haptics
  fulcrum_net fulcrum_drivers Threads::Threads)

# The package's components: each module with the modules it needs (transitively; FULCRUM_MODULES is in
# dependency order) and the outside packages they need, written into fulcrumConfig.cmake so that
# find_package(fulcrum CONFIG COMPONENTS core kinematics) looks only for Eigen.
set(fulcrum_package_of_Eigen3::Eigen Eigen3)
set(fulcrum_package_of_SuiteSparse::CHOLMOD CHOLMOD)
set(fulcrum_package_of_Threads::Threads Threads)
set(fulcrum_package_of_nlohmann_json::nlohmann_json nlohmann_json)
set(fulcrum_package_of_PkgConfig::SODIUM sodium)
set(fulcrum_package_of_yaml-cpp yaml-cpp)
# A module is built when its outside packages were found and the modules it needs are built.
set(FULCRUM_BUILT_MODULES "")
foreach(module IN LISTS FULCRUM_MODULES)
  set(missing "")
  foreach(dep IN LISTS fulcrum_deps_${module})
    if(dep MATCHES "^fulcrum_(.+)$")
      if(NOT CMAKE_MATCH_1 IN_LIST FULCRUM_BUILT_MODULES)
        list(APPEND missing "fulcrum::${CMAKE_MATCH_1}")
      endif()
    elseif(NOT TARGET ${dep})
      list(APPEND missing ${dep})
    endif()
  endforeach()
  if(missing)
    list(JOIN missing ", " missing)
    message(STATUS "fulcrum: module ${module} left out (needs ${missing})")
  else()
    list(APPEND FULCRUM_BUILT_MODULES ${module})
  endif()
endforeach()
set(FULCRUM_COMPONENT_TABLE "set(_fulcrum_components ${FULCRUM_BUILT_MODULES})\n")
foreach(module IN LISTS FULCRUM_MODULES)
  set(fulcrum_closure_${module} "")
  set(fulcrum_packages_${module} "")
  foreach(dep IN LISTS fulcrum_deps_${module})
    if(dep MATCHES "^fulcrum_(.+)$")
      list(APPEND fulcrum_closure_${module} ${CMAKE_MATCH_1} ${fulcrum_closure_${CMAKE_MATCH_1}})
      list(APPEND fulcrum_packages_${module} ${fulcrum_packages_${CMAKE_MATCH_1}})
    else()
      list(APPEND fulcrum_packages_${module} ${fulcrum_package_of_${dep}})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES fulcrum_closure_${module})
  list(REMOVE_DUPLICATES fulcrum_packages_${module})
  string(APPEND FULCRUM_COMPONENT_TABLE
    "set(_fulcrum_modules_${module} ${fulcrum_closure_${module}})\n"
    "set(_fulcrum_packages_${module} ${fulcrum_packages_${module}})\n")
endforeach()

foreach(module IN LISTS FULCRUM_BUILT_MODULES)
  add_library(fulcrum_${module} INTERFACE)
  add_library(fulcrum::${module} ALIAS fulcrum_${module})
  set_target_properties(fulcrum_${module} PROPERTIES EXPORT_NAME ${module})
  target_include_directories(fulcrum_${module} INTERFACE
    "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
    "$<BUILD_INTERFACE:${FULCRUM_GENERATED_INCLUDE_DIR}>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  target_compile_features(fulcrum_${module} INTERFACE cxx_std_20)
  target_link_libraries(fulcrum_${module} INTERFACE ${fulcrum_deps_${module}})
endforeach()

# fulcrum::fulcrum (fulcrum/fulcrum.hpp): every module that ships to a robot; `sim` is linked by name.
add_library(fulcrum_fulcrum INTERFACE)
add_library(fulcrum::fulcrum ALIAS fulcrum_fulcrum)
set_target_properties(fulcrum_fulcrum PROPERTIES EXPORT_NAME fulcrum)
foreach(module IN LISTS FULCRUM_BUILT_MODULES)
  if(NOT module STREQUAL "sim")
    target_link_libraries(fulcrum_fulcrum INTERFACE fulcrum_${module})
  endif()
endforeach()

# ---------------------------------------------------------------------------------------------------
# Warnings for the project's own targets only (never on the INTERFACE targets above).
add_library(fulcrum_warnings INTERFACE)
target_compile_options(fulcrum_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${FULCRUM_WARNINGS_AS_ERRORS}>:-Werror>)

# ---------------------------------------------------------------------------------------------------
# Docs: `cmake --build build --target docs` (Debian `doxygen`).
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  # Debian's libjs-mathjax renders the formulas offline; without it Doxygen's default location is used.
  set(FULCRUM_MATHJAX_RELPATH "")
  if(EXISTS /usr/share/javascript/mathjax/MathJax.js)
    set(FULCRUM_MATHJAX_RELPATH "file:///usr/share/javascript/mathjax")
  endif()
  configure_file(docs/Doxyfile.in "${PROJECT_BINARY_DIR}/Doxyfile" @ONLY)
  add_custom_target(docs
    COMMAND "${DOXYGEN_EXECUTABLE}" "${PROJECT_BINARY_DIR}/Doxyfile"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    COMMENT "Doxygen HTML of the public headers -> ${PROJECT_BINARY_DIR}/docs/html (undocumented entities: ${PROJECT_BINARY_DIR}/docs/warnings.txt)"
    VERBATIM)
endif()

if(FULCRUM_BUILD_TESTS OR FULCRUM_BUILD_BENCHMARKS)
  add_subdirectory(tests/support)
endif()
if(FULCRUM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FULCRUM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(FULCRUM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FULCRUM_BUILD_PYTHON)
  # Debian's Python (its NumPy, pytest and matplotlib), not whatever python3 comes first on PATH.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)  # uses the Python found above
  add_subdirectory(python)
endif()

# ---------------------------------------------------------------------------------------------------
# Install and export
if(FULCRUM_INSTALL)
  include(CMakePackageConfigHelpers)
  set(FULCRUM_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/fulcrum/cmake")
  install(DIRECTORY include/ DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(DIRECTORY "${FULCRUM_GENERATED_INCLUDE_DIR}/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  # Trained parameter files (the skill module's boundary scorer), for skill::loadBoundaryScorer.
  install(DIRECTORY data/ DESTINATION "${CMAKE_INSTALL_DATADIR}/fulcrum")
  list(TRANSFORM FULCRUM_BUILT_MODULES PREPEND fulcrum_ OUTPUT_VARIABLE fulcrum_module_targets)
  install(TARGETS fulcrum_fulcrum ${fulcrum_module_targets} EXPORT fulcrumTargets)
  install(EXPORT fulcrumTargets NAMESPACE fulcrum:: DESTINATION "${FULCRUM_CMAKE_DIR}")
  configure_package_config_file(cmake/fulcrumConfig.cmake.in "${PROJECT_BINARY_DIR}/fulcrumConfig.cmake"
    INSTALL_DESTINATION "${FULCRUM_CMAKE_DIR}")
  # While 0.x, a minor release may break the API: only the same minor version is compatible.
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/fulcrumConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/fulcrumConfig.cmake" "${PROJECT_BINARY_DIR}/fulcrumConfigVersion.cmake"
    cmake/FindCHOLMOD.cmake DESTINATION "${FULCRUM_CMAKE_DIR}")
  configure_file(cmake/fulcrum.pc.in "${PROJECT_BINARY_DIR}/fulcrum.pc" @ONLY)
  install(FILES "${PROJECT_BINARY_DIR}/fulcrum.pc" DESTINATION "${CMAKE_INSTALL_DATADIR}/pkgconfig")
endif()
