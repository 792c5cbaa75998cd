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
find_package(Eigen3 3.3 CONFIG REQUIRED)
include(CGAL_Eigen3_support)  # CGAL::Eigen3_support (Surface_mesh_deformation's solver)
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

# Extra configurations (each in its own build dir; tests/cpp_suite.rs runs them):
#  * MESHSEQ_SANITIZE: the C++ side (tests, reference code) built with
#    AddressSanitizer + UndefinedBehaviorSanitizer, leak detection on; the
#    Rust library is linked as installed (not instrumented).
#  * MESHSEQ_MEMCHECK: adds valgrind memcheck runs of short test filters,
#    labelled `memcheck` (ctest -L memcheck); incompatible with SANITIZE.
#  * MESHSEQ_BENCH: builds bench/arap_bench (not a test).
option(MESHSEQ_SANITIZE "Build the C++ side with -fsanitize=address,undefined" OFF)
option(MESHSEQ_MEMCHECK "Add valgrind memcheck tests (label memcheck)" OFF)
option(MESHSEQ_BENCH "Build the ARAP benchmark program" OFF)
if(MESHSEQ_SANITIZE AND MESHSEQ_MEMCHECK)
  message(FATAL_ERROR "MESHSEQ_SANITIZE and MESHSEQ_MEMCHECK exclude each other")
endif()
set(_test_env "MESHSEQ_DATA_DIR=${MESHSEQ_DATA_DIR}")
if(MESHSEQ_SANITIZE)
  set(_san -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # -O1 (after the build type's -O3, so it wins): much cheaper to compile
  # under the sanitizers, still what the sanitizer documentation recommends.
  add_compile_options(${_san} -g -O1)
  add_link_options(${_san})
  list(APPEND _test_env "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0"
                        "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endif()

# Reference code (readers, reference Laplacians, CGAL cross-checks): no
# dependency on meshseq, so it compiles while cargo builds and is never
# rebuilt because of the crate. MESHSEQ_REF_LIBRARY may name a
# libmeshseq_ref.a already built from these sources by a plain configuration:
# the extra configurations of tests/cpp_suite.rs link that one instead of
# compiling the CGAL translation units again (the reference code is then not
# instrumented by MESHSEQ_SANITIZE; leave it empty to instrument it too).
set(MESHSEQ_REF_LIBRARY "" CACHE FILEPATH "Prebuilt libmeshseq_ref.a of these sources, or empty")
if(MESHSEQ_REF_LIBRARY)
  add_library(meshseq_ref STATIC IMPORTED)
  set_target_properties(meshseq_ref PROPERTIES
    IMPORTED_LOCATION "${MESHSEQ_REF_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CMAKE_CURRENT_SOURCE_DIR}"
    INTERFACE_COMPILE_FEATURES cxx_std_17
    INTERFACE_LINK_LIBRARIES "OpenMeshCore;CGAL::CGAL;CGAL::Eigen3_support")
else()
  add_library(meshseq_ref STATIC
    reference/obj_plain.cpp
    reference/openmesh_io.cpp
    reference/cgal_reference.cpp
    reference/cgal_arap.cpp)
  target_include_directories(meshseq_ref PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_features(meshseq_ref PUBLIC cxx_std_17)
  target_compile_options(meshseq_ref PRIVATE ${_warnings})
  target_link_libraries(meshseq_ref PRIVATE OpenMeshCore CGAL::CGAL CGAL::Eigen3_support)
endif()

add_executable(meshseq_tests test_c_api.cpp test_real_data.cpp test_laplacian.cpp test_arap.cpp)
target_compile_options(meshseq_tests PRIVATE ${_warnings})
target_link_libraries(meshseq_tests PRIVATE meshseq::meshseq meshseq_ref Eigen3::Eigen
                      GTest::gtest_main)
# Semicolons separate the variables inside the ENVIRONMENT property.
string(REPLACE ";" "\\;" _test_env_escaped "${_test_env}")
gtest_discover_tests(meshseq_tests
  PROPERTIES ENVIRONMENT "${_test_env_escaped}"
  DISCOVERY_TIMEOUT 60)

if(MESHSEQ_MEMCHECK)
  find_program(VALGRIND_EXECUTABLE valgrind REQUIRED)
  # Short runs only (valgrind is slow): the C API on hand-made meshes, and
  # a few frames of elastic-cow through sequence, Laplacian, factor and ARAP.
  # Only definite and indirect leaks are errors: the Rust library's rayon
  # pool threads live until exit and show as "possibly lost".
  set(_valgrind ${VALGRIND_EXECUTABLE} --error-exitcode=1 --leak-check=full
                --errors-for-leak-kinds=definite,indirect --show-leak-kinds=definite,indirect
                --track-origins=yes --num-callers=30)
  foreach(_case
      "c_api:Validation*:NullArguments.*:Buffers.*:LastError.*:Status.*:Versions.*:Options.*"
      "smoke:Smoke.*")
    string(REPLACE ":" ";" _parts "${_case}")
    list(GET _parts 0 _name)
    string(REPLACE "${_name}:" "" _filter "${_case}")
    add_test(NAME memcheck.${_name}
      COMMAND ${_valgrind} $<TARGET_FILE:meshseq_tests> --gtest_filter=${_filter})
    set_tests_properties(memcheck.${_name} PROPERTIES LABELS memcheck
      ENVIRONMENT "${_test_env}" TIMEOUT 900)
  endforeach()
endif()

if(MESHSEQ_BENCH)
  add_executable(arap_bench bench/arap_bench.cpp)
  target_compile_options(arap_bench PRIVATE ${_warnings})
  target_link_libraries(arap_bench PRIVATE meshseq::meshseq meshseq_ref Eigen3::Eigen)
endif()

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

# Reproducers of a hostile C caller (re-entry from a progress callback,
# huge targets, a huge thread count): alone, and under valgrind with
# MESHSEQ_MEMCHECK.
add_executable(hostile_c hostile_c.c)
set_target_properties(hostile_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(hostile_c PRIVATE ${_strict})
target_link_libraries(hostile_c PRIVATE meshseq::meshseq m)
add_test(NAME hostile.c_reproducers COMMAND hostile_c)
set_tests_properties(hostile.c_reproducers PROPERTIES PASS_REGULAR_EXPRESSION "hostile_c: ok")
if(MESHSEQ_MEMCHECK)
  add_test(NAME memcheck.hostile_c COMMAND ${_valgrind} $<TARGET_FILE:hostile_c>)
  set_tests_properties(memcheck.hostile_c PROPERTIES LABELS memcheck TIMEOUT 900
    PASS_REGULAR_EXPRESSION "hostile_c: ok")
endif()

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
