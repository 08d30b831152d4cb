cmake_minimum_required(VERSION 3.16)
# C is enabled because ITK's HDF5 module probes a C compiler.
project(vol2 VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VOL2_BUILD_TESTS "Build the tests" ON)
option(VOL2_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(VOL2_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(EXPAT REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(ITK REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONRRD ITKIOMeta ITKIOVTK ITKIOGDCM)
find_package(assimp REQUIRED)  # triangle meshes: OBJ, PLY, STL
find_package(Boost 1.74 REQUIRED)  # Beast and Asio, header-only
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_library(NIFTI_IO_LIBRARY niftiio REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti1_io.h PATH_SUFFIXES nifti REQUIRED)

include(GNUInstallDirs)
# the installed command finds the installed library next to it
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

file(GLOB_RECURSE VOL2_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/io/*.cpp src/render/*.cpp src/pipeline/*.cpp src/transport/*.cpp src/sampling/*.cpp
  src/server/*.cpp)
add_library(vol2 SHARED ${VOL2_SOURCES})
add_library(vol2::vol2 ALIAS vol2)
target_include_directories(vol2
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${NIFTI_INCLUDE_DIR})
target_link_libraries(vol2 PUBLIC glm::glm Threads::Threads
  PRIVATE MPI::MPI_CXX PNG::PNG ZLIB::ZLIB EXPAT::EXPAT nlohmann_json::nlohmann_json ${ITK_LIBRARIES} ${NIFTI_IO_LIBRARY}
          Boost::headers PkgConfig::TURBOJPEG assimp::assimp)
# ITK's include directories only where ITK is used, to keep other files quick to compile.
target_include_directories(vol2 SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_compile_options(vol2 PRIVATE -Wall -Wextra -O3 -march=x86-64-v2)
# the vector kernels, each called only where the CPU has its instructions; rounded like the scalar code
# (GCC 12 warns of the undefined vectors inside its own intrinsics: not ours to mend)
set_source_files_properties(src/render/simd_avx2.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx2;-ffp-contract=off;-Wno-uninitialized")
set_source_files_properties(src/render/simd_avx512.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx512f;-ffp-contract=off;-Wno-uninitialized")
set_target_properties(vol2 PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

file(GLOB VOL2_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(vol2-cli ${VOL2_APP_SOURCES})
set_target_properties(vol2-cli PROPERTIES OUTPUT_NAME vol2)
target_include_directories(vol2-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vol2-cli PRIVATE vol2 nlohmann_json::nlohmann_json Boost::headers)
# the viewer page in the source tree, for a command run from the build tree
target_compile_definitions(vol2-cli PRIVATE VOL2_SOURCE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
target_compile_options(vol2-cli PRIVATE -Wall -Wextra)

add_executable(embed-example examples/render_in_memory.cpp)
target_link_libraries(embed-example PRIVATE vol2)

install(TARGETS vol2 vol2-cli EXPORT vol2Targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/vol2 DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vol2/web)
install(EXPORT vol2Targets NAMESPACE vol2:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vol2)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/vol2Config.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/vol2Config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vol2)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vol2ConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vol2Config.cmake ${CMAKE_CURRENT_BINARY_DIR}/vol2ConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vol2)

if(VOL2_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
