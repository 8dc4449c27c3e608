# Test pyramid: unit/ (mirrors the source tree, label "unit"), integration/ (scenarios in sim and
# servers on loopback, label "integration"), e2e/ (browser, label "e2e"), bench/ (Google Benchmark).
find_package(GTest REQUIRED)
include(GoogleTest)

# bisnav_add_test(<name> SOURCES <files...> LIBS <targets...> [LABEL unit|integration] [TIMEOUT s] [RUN_SERIAL])
# RUN_SERIAL: the test measures timing (load tests) and must not share the cores with other tests.
# Tests run with the repository root as working directory, so ../shared/data resolves beside it.
function(bisnav_add_test name)
  cmake_parse_arguments(T "RUN_SERIAL" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main bisnav_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(T_LABEL STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY BISNAV_UNIT_TESTS ${name})
  endif()
  set(serial FALSE)
  if(T_RUN_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT} RUN_SERIAL ${serial}
    DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(integration)

# `cmake --build <dir> --target bisnav_unit_tests` builds only what `ctest -L unit` runs (the sanitizer job).
get_property(bisnav_unit_tests GLOBAL PROPERTY BISNAV_UNIT_TESTS)
add_custom_target(bisnav_unit_tests)
if(bisnav_unit_tests)
  add_dependencies(bisnav_unit_tests ${bisnav_unit_tests})
endif()
if(BISNAV_BENCH)
  add_subdirectory(bench)
endif()
