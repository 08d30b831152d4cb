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

# The installed package: headers, library, CMake config, the command.
add_test(NAME install_and_embed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_embed PROPERTIES TIMEOUT 300)
