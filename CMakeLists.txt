# Builds the meshseq C ABI crate (capi/, package meshseq-capi) with cargo and
# installs it as a C library:
# libmeshseq.so.<version> (SONAME libmeshseq.so.<ABI>), libmeshseq.a, the
# header(s), a CMake package (meshseq::meshseq, meshseq::meshseq_static) and
# a pkg-config file.
cmake_minimum_required(VERSION 3.20)

# The version lives in Cargo.toml only: read it from the [package] table.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml" _meshseq_cargo_toml)
if(NOT _meshseq_cargo_toml MATCHES "\\[package\\][^[]*\nversion[ \t]*=[ \t]*\"([0-9]+)\\.([0-9]+)\\.([0-9]+)\"")
  message(FATAL_ERROR "cannot find the package version in Cargo.toml")
endif()
set(_meshseq_version "${CMAKE_MATCH_1}.${CMAKE_MATCH_2}.${CMAKE_MATCH_3}")

project(meshseq VERSION ${_meshseq_version} LANGUAGES C
  DESCRIPTION "Space-time Laplace operator and ARAP editing for animated triangle meshes")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The ABI version (the SONAME suffix) lives in the generated header.
set(MESHSEQ_HEADER "${CMAKE_CURRENT_SOURCE_DIR}/include/meshseq.h")
file(STRINGS "${MESHSEQ_HEADER}" _meshseq_abi_line REGEX "^#define MESHSEQ_ABI_VERSION [0-9]+")
if(NOT _meshseq_abi_line MATCHES "MESHSEQ_ABI_VERSION ([0-9]+)")
  message(FATAL_ERROR "cannot find MESHSEQ_ABI_VERSION in ${MESHSEQ_HEADER}")
endif()
set(MESHSEQ_ABI_VERSION "${CMAKE_MATCH_1}")
foreach(_part MAJOR MINOR PATCH)
  file(STRINGS "${MESHSEQ_HEADER}" _line REGEX "^#define MESHSEQ_VERSION_${_part} [0-9]+")
  string(REGEX REPLACE ".* ([0-9]+)$" "\\1" _value "${_line}")
  if(NOT _value STREQUAL PROJECT_VERSION_${_part})
    message(FATAL_ERROR "include/meshseq.h has MESHSEQ_VERSION_${_part} ${_value}, "
                        "Cargo.toml has ${PROJECT_VERSION}: regenerate the header")
  endif()
endforeach()

find_program(CARGO_EXECUTABLE cargo)

# Our own target dir, so that a cargo running this CMake build from inside
# `cargo test` never waits on the outer cargo's target-dir lock.
set(MESHSEQ_CARGO_TARGET_DIR "${CMAKE_CURRENT_BINARY_DIR}/cargo-target"
  CACHE PATH "CARGO_TARGET_DIR of the cargo build of the crate")
# Or libraries that are already built: the release output directory of
# `cargo build --release -p meshseq-capi` (e.g. <repo>/target/release). CMake
# then runs no cargo and packages those files as they are.
set(MESHSEQ_PREBUILT_LIB_DIR "" CACHE PATH
  "Directory with libmeshseq.so and libmeshseq.a built by cargo (skips the cargo build)")

if(MESHSEQ_PREBUILT_LIB_DIR)
  set(_cargo_out "${MESHSEQ_PREBUILT_LIB_DIR}")
else()
  set(_cargo_out "${MESHSEQ_CARGO_TARGET_DIR}/release")
endif()
set(_cargo_shared "${_cargo_out}/${CMAKE_SHARED_LIBRARY_PREFIX}meshseq${CMAKE_SHARED_LIBRARY_SUFFIX}")
set(_cargo_static "${_cargo_out}/${CMAKE_STATIC_LIBRARY_PREFIX}meshseq${CMAKE_STATIC_LIBRARY_SUFFIX}")

# Versioned names, as a system library has them.
set(_lib_real "libmeshseq.so.${PROJECT_VERSION}")
set(_lib_soname "libmeshseq.so.${MESHSEQ_ABI_VERSION}")
set(_lib_dev "libmeshseq.so")
set(_stage "${CMAKE_CURRENT_BINARY_DIR}/lib")

# The staging steps (versioned names and symlinks), after the cargo build.
set(_stage_commands
  COMMAND ${CMAKE_COMMAND} -E make_directory "${_stage}"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_cargo_shared}" "${_stage}/${_lib_real}"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_cargo_static}" "${_stage}/libmeshseq.a"
  COMMAND ${CMAKE_COMMAND} -E create_symlink "${_lib_real}" "${_stage}/${_lib_soname}"
  COMMAND ${CMAKE_COMMAND} -E create_symlink "${_lib_soname}" "${_stage}/${_lib_dev}")
set(_stage_byproducts
  "${_stage}/${_lib_real}" "${_stage}/${_lib_soname}" "${_stage}/${_lib_dev}"
  "${_stage}/libmeshseq.a")

if(MESHSEQ_PREBUILT_LIB_DIR)
  foreach(_lib "${_cargo_shared}" "${_cargo_static}")
    if(NOT EXISTS "${_lib}")
      message(FATAL_ERROR "MESHSEQ_PREBUILT_LIB_DIR: ${_lib} does not exist "
                          "(build it with: cargo build --release -p meshseq-capi)")
    endif()
  endforeach()
  add_custom_target(meshseq_cargo ALL
    ${_stage_commands}
    BYPRODUCTS ${_stage_byproducts}
    COMMENT "staging the prebuilt libraries of ${MESHSEQ_PREBUILT_LIB_DIR}"
    VERBATIM)
else()
  if(NOT CARGO_EXECUTABLE)
    message(FATAL_ERROR "cargo not found (or set MESHSEQ_PREBUILT_LIB_DIR)")
  endif()
  # cargo decides itself what is out of date, so it runs on every build.
  add_custom_target(meshseq_cargo ALL
    COMMAND ${CMAKE_COMMAND} -E env "CARGO_TARGET_DIR=${MESHSEQ_CARGO_TARGET_DIR}"
            "${CARGO_EXECUTABLE}" build --release --locked -p meshseq-capi
            --manifest-path "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml"
    ${_stage_commands}
    BYPRODUCTS "${_cargo_shared}" "${_cargo_static}" ${_stage_byproducts}
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    COMMENT "cargo build --release --locked -p meshseq-capi (CARGO_TARGET_DIR=${MESHSEQ_CARGO_TARGET_DIR})"
    USES_TERMINAL
    VERBATIM)
endif()

# What the static library needs besides itself, from
#   cargo rustc --release --crate-type staticlib -- --print native-static-libs
# (determined once; re-check when a dependency changes).
set(MESHSEQ_STATIC_DEPS "-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc")
string(REPLACE "-l" "" MESHSEQ_STATIC_DEPS_CMAKE "${MESHSEQ_STATIC_DEPS}")
separate_arguments(MESHSEQ_STATIC_DEPS_CMAKE UNIX_COMMAND "${MESHSEQ_STATIC_DEPS_CMAKE}")

# --- install ---------------------------------------------------------------
install(FILES "${_stage}/${_lib_real}" DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
              WORLD_READ WORLD_EXECUTE)
# The symlinks are installed as symlinks.
install(FILES "${_stage}/${_lib_soname}" "${_stage}/${_lib_dev}" "${_stage}/libmeshseq.a"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES "${MESHSEQ_HEADER}" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/include/meshseq.hpp")
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/include/meshseq.hpp"
    DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
endif()

set(MESHSEQ_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/meshseq"
  CACHE STRING "Where meshseqConfig.cmake is installed (relative to the prefix)")

configure_package_config_file(cmake/meshseqConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/meshseqConfig.cmake"
  INSTALL_DESTINATION "${MESHSEQ_INSTALL_CMAKEDIR}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
# While the version is 0.x a new minor release may break the ABI.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_compat SameMinorVersion)
else()
  set(_compat SameMajorVersion)
endif()
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/meshseqConfigVersion.cmake"
  COMPATIBILITY ${_compat})
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/meshseqConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/meshseqConfigVersion.cmake"
  DESTINATION "${MESHSEQ_INSTALL_CMAKEDIR}")

# pkg-config: paths relative to the .pc file, so the prefix can move.
file(RELATIVE_PATH MESHSEQ_PC_PREFIX_FROM_PCDIR
  "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" MESHSEQ_PC_PREFIX_FROM_PCDIR "${MESHSEQ_PC_PREFIX_FROM_PCDIR}")
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  message(FATAL_ERROR "CMAKE_INSTALL_LIBDIR and CMAKE_INSTALL_INCLUDEDIR must be relative")
endif()
configure_file(cmake/meshseq.pc.in "${CMAKE_CURRENT_BINARY_DIR}/meshseq.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/meshseq.pc"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
