# The C/C++ test suite of meshseq. It consumes an *installed* meshseq, the
# way users do, so packaging mistakes fail here:
#   cmake -S cpp_tests -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build
#   ctest --test-dir build --output-on-failure
cmake_minimum_required(VERSION 3.20)
project(meshseq_cpp_tests LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(meshseq CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(CGAL CONFIG REQUIRED)
find_package(GTest REQUIRED)
find_program(READELF_EXECUTABLE readelf REQUIRED)
include(GoogleTest)
enable_testing()

if(DEFINED ENV{MESHSEQ_DATA_DIR})
  set(_data_default "$ENV{MESHSEQ_DATA_DIR}")
else()
  get_filename_component(_data_default "${CMAKE_CURRENT_SOURCE_DIR}/../../shared/data" ABSOLUTE)
endif()
set(MESHSEQ_DATA_DIR "${_data_default}" CACHE PATH "Folder of the shared mesh sequences")

set(_warnings -Wall -Wextra -pedantic)

# Reference code (readers, CGAL cross-checks): no dependency on meshseq, so
# it compiles while cargo builds and is never rebuilt because of the crate.
add_library(meshseq_ref STATIC
  reference/obj_plain.cpp
  reference/openmesh_io.cpp
  reference/cgal_summary.cpp)
target_include_directories(meshseq_ref PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_features(meshseq_ref PUBLIC cxx_std_17)
target_compile_options(meshseq_ref PRIVATE ${_warnings})
target_link_libraries(meshseq_ref PRIVATE OpenMeshCore CGAL::CGAL)

add_executable(meshseq_tests test_c_api.cpp test_real_data.cpp)
target_compile_options(meshseq_tests PRIVATE ${_warnings})
target_link_libraries(meshseq_tests PRIVATE meshseq::meshseq meshseq_ref GTest::gtest_main)
gtest_discover_tests(meshseq_tests
  PROPERTIES ENVIRONMENT "MESHSEQ_DATA_DIR=${MESHSEQ_DATA_DIR}"
  DISCOVERY_TIMEOUT 60)

# The header alone, twice included, as C99 and C++17 with warnings as errors;
# one program links the static library, the other the shared one.
set(_strict -Wall -Wextra -Werror -pedantic)
add_executable(header_c99 header_c99.c)
set_target_properties(header_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(header_c99 PRIVATE ${_strict})
target_link_libraries(header_c99 PRIVATE meshseq::meshseq_static)
add_test(NAME header.c99_static COMMAND header_c99)
set_tests_properties(header.c99_static PROPERTIES PASS_REGULAR_EXPRESSION "header_c99: ok")

add_executable(header_cxx17 header_cxx17.cpp)
set_target_properties(header_cxx17 PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(header_cxx17 PRIVATE ${_strict})
target_link_libraries(header_cxx17 PRIVATE meshseq::meshseq)
add_test(NAME header.cxx17_shared COMMAND header_cxx17)
set_tests_properties(header.cxx17_shared PROPERTIES PASS_REGULAR_EXPRESSION "header_cxx17: ok")

# The installed files themselves: versioned names, SONAME, relocatable
# package files, pkg-config flags, version compatibility.
get_filename_component(_prefix "${meshseq_DIR}/../../.." ABSOLUTE)
get_target_property(_lib meshseq::meshseq IMPORTED_LOCATION)
get_filename_component(_libdir "${_lib}" DIRECTORY)
file(RELATIVE_PATH _libdir "${_prefix}" "${_libdir}")
add_test(NAME package.installed_files
  COMMAND "${CMAKE_COMMAND}" "-DPREFIX=${_prefix}" "-DLIBDIR=${_libdir}"
          "-DVERSION=${meshseq_VERSION}" "-DABI=${meshseq_ABI_VERSION}"
          "-DREADELF=${READELF_EXECUTABLE}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake")
