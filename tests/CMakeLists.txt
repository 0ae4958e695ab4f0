# tests/: GoogleTest under ctest, one test file per module, mirroring the source tree.
# Labels: every test has "unit" or "integration"; tests that take more than ~20 s also have "slow"
# (run them apart with `ctest -L slow`, or skip them with `ctest -LE slow`).
find_package(GTest REQUIRED)
include(GoogleTest)

# chainlab_test(NAME SOURCES... LIBS lib... [LABELS label...]): one test executable linking only
# the libraries it tests (so that, e.g., the master's tests link without the simulator), its cases
# registered with ctest by gtest_discover_tests. CHAINLAB_BINARY is the path of the built `chainlab`
# executable, for tests that run it as a separate process.
function(chainlab_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LIBS)
    message(FATAL_ERROR "chainlab_test(${name}): LIBS is required")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CHAINLAB_BINARY="$<TARGET_FILE:chainlab>"
                             CHAINLAB_SMALL_CONFIG="${PROJECT_SOURCE_DIR}/tests/integration/small.toml")
  add_dependencies(${name} chainlab)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  # Labels are set after discovery: gtest_discover_tests(PROPERTIES LABELS a;b) passes them on a
  # command line and keeps only the first. This file runs after the discovered tests' file, whose
  # ${name}_TESTS lists them.
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file}
       "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(worker)
add_subdirectory(campaign)
add_subdirectory(store)
add_subdirectory(master)
add_subdirectory(dashboard)
add_subdirectory(cli)
add_subdirectory(integration)
add_subdirectory(deploy)
add_subdirectory(docs)
add_subdirectory(analysis)

# The architecture the folders promise (architecture_test.sh): which room may include which, SQL
# only in store/, ZeroMQ only where a network belongs. Plain greps over the sources.
add_test(NAME architecture.includes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture.includes PROPERTIES LABELS unit)
