find_package(GTest REQUIRED)
include(GoogleTest)

# Real public data sets live beside the checkout, never inside it.
get_filename_component(VOL2_SHARED_DATA ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)

# Helpers every test can use: where the data is, running the CLI.
add_library(vol2_test_support STATIC test_support.cpp)
target_include_directories(vol2_test_support PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vol2_test_support PUBLIC vol2 GTest::gtest_main nlohmann_json::nlohmann_json PNG::PNG)
target_compile_definitions(vol2_test_support PUBLIC
  VOL2_SHARED_DATA="${VOL2_SHARED_DATA}"
  VOL2_CLI="$<TARGET_FILE:vol2-cli>"
  VOL2_MPIEXEC="${MPIEXEC_EXECUTABLE}")

# One executable per *_test.cpp.
file(GLOB VOL2_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${VOL2_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vol2_test_support)
  add_dependencies(${name} vol2-cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# run by mpi_test under mpirun (a program of its own: every rank runs it)
add_executable(mpi_update_program mpi_update_program.cpp)
target_include_directories(mpi_update_program PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpi_update_program PRIVATE vol2)
add_dependencies(mpi_test mpi_update_program)
target_compile_definitions(mpi_test PRIVATE VOL2_MPI_UPDATE_PROGRAM="$<TARGET_FILE:mpi_update_program>")

# the protocol test talks to the server in-process, with a Beast client
target_link_libraries(serve_protocol_test PRIVATE Boost::headers)
target_compile_definitions(serve_protocol_test PRIVATE VOL2_SOURCE_WEB_DIR="${CMAKE_SOURCE_DIR}/web")

# The viewer in headless Chromium: the system's browser, driven by
# playwright-core (scripts/install-deps.sh installs both).
find_program(NODE_EXECUTABLE node)
set(VOL2_CHROMIUM /usr/bin/chromium)
if(NODE_EXECUTABLE AND EXISTS ${VOL2_CHROMIUM} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/browser/node_modules/playwright-core)
  add_test(NAME viewer_browser
    COMMAND ${NODE_EXECUTABLE} viewer.test.mjs $<TARGET_FILE:vol2-cli> ${CMAKE_BINARY_DIR}/test-artifacts
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/browser)
  set_tests_properties(viewer_browser PROPERTIES TIMEOUT 300 ENVIRONMENT CHROMIUM=${VOL2_CHROMIUM})
  add_test(NAME viewer_geometry_browser
    COMMAND ${NODE_EXECUTABLE} geometry.test.mjs $<TARGET_FILE:vol2-cli> ${CMAKE_BINARY_DIR}/test-artifacts
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/browser)
  set_tests_properties(viewer_geometry_browser PROPERTIES TIMEOUT 300 ENVIRONMENT CHROMIUM=${VOL2_CHROMIUM})
else()
  message(STATUS "viewer_browser test skipped: needs node, ${VOL2_CHROMIUM} and npm ci in tests/browser")
endif()

# The installed package: headers, library, CMake config, the command.
add_test(NAME install_and_embed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_embed PROPERTIES TIMEOUT 300)
