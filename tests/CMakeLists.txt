include(GoogleTest)
find_package(GTest REQUIRED)

# fulcrum_add_test_module(<module> <sources>...): one GoogleTest executable per module,
# fulcrum_test_<module>, with the allocation guard and the project's warnings.
function(fulcrum_add_test_module module)
  set(target fulcrum_test_${module})
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE fulcrum::${module} fulcrum_test_support fulcrum_warnings
    fulcrum_test_main GTest::gtest)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

add_subdirectory(core)
add_subdirectory(kinematics)
add_subdirectory(trajectory)
add_subdirectory(task)
add_subdirectory(vision)
add_subdirectory(io)
add_subdirectory(skill)
add_subdirectory(fem)
add_subdirectory(haptics)
add_subdirectory(net)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(fuzz)

# ---- header self-containment: one generated TU per public header, including only that header ----
file(GLOB_RECURSE fulcrum_public_headers RELATIVE "${PROJECT_SOURCE_DIR}/include"
  CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/fulcrum/*.hpp")
# Each header's TU links only its own module's target (fulcrum/<m>/x.hpp and fulcrum/<m>.hpp: fulcrum::<m>;
# fulcrum.hpp: the umbrella), so a module whose target lacks a library its headers need fails here.
add_custom_target(fulcrum_header_check)
foreach(module IN LISTS FULCRUM_MODULES ITEMS fulcrum)
  set(sources "")
  foreach(header IN LISTS fulcrum_public_headers)
    set(owner fulcrum)
    if(header MATCHES "^fulcrum/([a-z_]+)[/.]")
      set(owner "${CMAKE_MATCH_1}")
    endif()
    if(NOT owner STREQUAL module)
      continue()
    endif()
    string(MAKE_C_IDENTIFIER "${header}" stem)
    set(tu "${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp")
    file(CONFIGURE OUTPUT "${tu}" CONTENT "#include \"${header}\"\n#include \"${header}\"  // include guard works\n")
    list(APPEND sources "${tu}")
  endforeach()
  add_library(fulcrum_header_check_${module} OBJECT ${sources})
  target_link_libraries(fulcrum_header_check_${module} PRIVATE fulcrum::${module} fulcrum_warnings)
  add_dependencies(fulcrum_header_check fulcrum_header_check_${module})
endforeach()

# ---- the module graph: acyclic, CMake links what the headers include, docs/index.md current ---------
find_program(FULCRUM_PYTHON3 python3)
if(FULCRUM_PYTHON3)
  add_test(NAME docs.module_graph COMMAND ${FULCRUM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/module_graph.py --check)
  set_tests_properties(docs.module_graph PROPERTIES LABELS docs)
else()
  message(STATUS "fulcrum: no python3, docs.module_graph is not run")
endif()

# ---- consumers: an installed prefix via find_package, and add_subdirectory -------------------------
if(NOT FULCRUM_SKIP_CONSUMER_TESTS)
  add_test(NAME consumer.installed
    COMMAND "${CMAKE_COMMAND}" -DMODE=installed -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-installed
            -DGENERATOR=${CMAKE_GENERATOR} -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake")
  add_test(NAME consumer.subdirectory
    COMMAND "${CMAKE_COMMAND}" -DMODE=subdirectory -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-subdirectory
            -DGENERATOR=${CMAKE_GENERATOR} -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake")
  set_tests_properties(consumer.installed consumer.subdirectory PROPERTIES LABELS consumer TIMEOUT 600)
  # One project per component against an installed prefix, with every outside package the component
  # does not need hidden from CMake: `find_package(fulcrum CONFIG COMPONENTS kinematics)` works with only
  # Eigen, and no header of a component includes a library it does not link.
  add_test(NAME consumer.component_prefix
    COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${CMAKE_CURRENT_BINARY_DIR}/component-prefix")
  set_tests_properties(consumer.component_prefix PROPERTIES FIXTURES_SETUP component_prefix LABELS consumer)
  set(fulcrum_hide_name_nlohmann_json nlohmann_json)
  set(fulcrum_hide_name_Threads Threads)
  set(fulcrum_hide_name_sodium PkgConfig)
  set(fulcrum_hide_name_yaml-cpp yaml-cpp)
  set(fulcrum_hide_name_CHOLMOD CHOLMOD)
  foreach(module IN LISTS FULCRUM_MODULES)
    set(hidden "")
    foreach(p nlohmann_json Threads sodium yaml-cpp CHOLMOD)
      if(NOT p IN_LIST fulcrum_packages_${module})
        list(APPEND hidden ${fulcrum_hide_name_${p}})
      endif()
    endforeach()
    # Lists travel as comma-separated words (run_component.cmake splits them).
    string(REPLACE ";" "," allowed "${fulcrum_packages_${module}}")
    string(REPLACE ";" "," hidden "${hidden}")
    add_test(NAME consumer.component.${module}
      COMMAND "${CMAKE_COMMAND}" -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/component-prefix
              -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/component-${module}
              -DGENERATOR=${CMAKE_GENERATOR} -DCOMPONENT=${module} "-DALLOWED=${allowed}" "-DHIDDEN=${hidden}"
              -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_component.cmake")
    set_tests_properties(consumer.component.${module} PROPERTIES FIXTURES_REQUIRED component_prefix
                         LABELS consumer TIMEOUT 300)
  endforeach()
  # The same by add_subdirectory: with only Eigen, a parent project gets fulcrum::core and
  # fulcrum::kinematics (the other modules are left out with a message).
  foreach(module core kinematics)
    add_test(NAME consumer.component_subdirectory.${module}
      COMMAND "${CMAKE_COMMAND}" -DSUBDIRECTORY=ON -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/component-subdirectory-${module}
              -DGENERATOR=${CMAKE_GENERATOR} -DCOMPONENT=${module} -DALLOWED=Eigen3
              -DHIDDEN=nlohmann_json,Threads,PkgConfig,yaml-cpp,CHOLMOD
              -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_component.cmake")
    set_tests_properties(consumer.component_subdirectory.${module} PROPERTIES LABELS consumer TIMEOUT 300)
  endforeach()
  # A configure without CHOLMOD must fail with a message naming the Debian package.
  add_test(NAME consumer.findcholmod_message
    COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/findcholmod-missing
            -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_findcholmod_missing.cmake")
  set_tests_properties(consumer.findcholmod_message PROPERTIES LABELS consumer TIMEOUT 120)
endif()

# ---- docs: Doxygen of the public headers builds, and reports no undocumented public entity ----------
if(DOXYGEN_FOUND)
  add_test(NAME docs.doxygen
    COMMAND "${CMAKE_COMMAND}" -DDOXYGEN=${DOXYGEN_EXECUTABLE} -DDOXYFILE=${PROJECT_BINARY_DIR}/Doxyfile
            -DWARNINGS=${PROJECT_BINARY_DIR}/docs/warnings.txt -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -P "${CMAKE_CURRENT_SOURCE_DIR}/check_docs.cmake")
  set_tests_properties(docs.doxygen PROPERTIES LABELS docs TIMEOUT 300)
else()
  message(STATUS "doxygen not found: the docs.doxygen test is not defined (apt-get install doxygen)")
endif()
