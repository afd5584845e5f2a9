# SPDX-License-Identifier: MIT
# quatspec's C libraries, for C users and for the Python wheel.
#
# Every C target is read from generated/targets.json (each target's `c_build`: sources,
# headers, library name), so a new C target needs no edit here.
#
#   cmake -S . -B build/cmake && cmake --build build/cmake && cmake --install build/cmake --prefix P
#     (a Release build unless -DCMAKE_BUILD_TYPE says otherwise)
#     per C library L: P/lib/libL.so.X.Y.Z (SONAME libL.so.<soversion>) and libL.a, its headers
#     in P/include, P/lib/pkgconfig/L.pc, and the CMake package P/lib/cmake/quatspec:
#     find_package(quatspec) gives quatspec::L (shared) and quatspec::L_static.
#   pip install . / pip wheel .  (scikit-build-core sets SKBUILD)
#     builds each library as a plain libL.so inside the `quatspec` package, where the NumPy
#     package's loader (quatspec/_native.py) looks for it; without a C compiler the wheel
#     carries the pure-NumPy code only, with a warning.
# docs/design.md, "Packaging", says why it is built this way.
cmake_minimum_required(VERSION 3.19)  # string(JSON)

# Release (-O3 -DNDEBUG with gcc and clang), as the wheel is built, when the user names no
# build type: CMake's own default compiles without optimisation.  Asked before project(),
# which creates the (empty) cache entry, so that an explicit -DCMAKE_BUILD_TYPE= (CMake's
# plain flags), a CMAKE_BUILD_TYPE in the environment or a multi-config generator's
# --config still decide.
get_property(_qs_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NOT DEFINED CACHE{CMAKE_BUILD_TYPE} AND NOT DEFINED ENV{CMAKE_BUILD_TYPE} AND NOT _qs_multi_config)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "the build type (Release unless given: -DCMAKE_BUILD_TYPE=...)")
  message(STATUS "quatspec: no build type given: Release (-DCMAKE_BUILD_TYPE=... picks another)")
endif()

# the version: pyproject.toml's [project].version, the one source of truth
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(_qs_version "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _qs_version_line
       REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"" LIMIT_COUNT 1)
  string(REGEX REPLACE "^version = \"([^\"]+)\".*" "\\1" _qs_version "${_qs_version_line}")
endif()

project(quatspec VERSION ${_qs_version}
        DESCRIPTION "Unit quaternions for SO(3), generated from one symbolic spec"
        LANGUAGES NONE)

set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${CMAKE_CURRENT_SOURCE_DIR}/generated/targets.json"
             "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml")

# ABI version: while the major version is 0 every minor release may change the ABI
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(QUATSPEC_SOVERSION "0.${PROJECT_VERSION_MINOR}")
  set(_qs_compatibility SameMinorVersion)
else()
  set(QUATSPEC_SOVERSION "${PROJECT_VERSION_MAJOR}")
  set(_qs_compatibility SameMajorVersion)
endif()

if(SKBUILD)
  # Python files the wheel places by path (pyproject.toml's wheel.packages maps the packages):
  # the generator's commands as quatspec/_commands.py, and the pyproject.toml the shipped
  # generator reads the version from (generator/project.py: next to spec/ and generator/).
  # Before the compiler check: a wheel without the C kernels carries them too.
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/tools/installed_commands.py"
          DESTINATION "${SKBUILD_PLATLIB_DIR}/quatspec" RENAME _commands.py)
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml"
          DESTINATION "${SKBUILD_PLATLIB_DIR}/quatspec/_source")
endif()

include(CheckLanguage)
check_language(C)
if(NOT CMAKE_C_COMPILER)
  if(SKBUILD)
    message(WARNING
      "quatspec: no C compiler found: this wheel carries the pure-NumPy code only "
      "(correct, 2-4x slower at large batches; quatspec.backend() says so).  Install a C "
      "compiler (gcc or clang) and rebuild for the compiled kernels.")
    return()
  endif()
  message(FATAL_ERROR "quatspec: the C libraries need a C99 compiler (gcc or clang); none was found")
endif()
enable_language(C)

include(GNUInstallDirs)
include(CheckCCompilerFlag)
# Keep a*b + c as two roundings (clang contracts to FMA by default, which changes results
# the generated code relies on: its error bounds assume each operation rounds once).  Harmless where contraction is already off.
check_c_compiler_flag(-ffp-contract=off QUATSPEC_HAVE_FP_CONTRACT_OFF)
find_library(QUATSPEC_LIBM m)

# --------------------------------------------------------------- every C target's library
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/generated/targets.json" _qs_json)
string(JSON _qs_count LENGTH "${_qs_json}" targets)
math(EXPR _qs_last "${_qs_count} - 1")
set(QUATSPEC_LIBRARIES "")
foreach(_i RANGE ${_qs_last})
  string(JSON _build_type TYPE "${_qs_json}" targets ${_i} c_build)
  if(NOT _build_type STREQUAL "OBJECT")
    continue()
  endif()
  string(JSON _lib GET "${_qs_json}" targets ${_i} c_build library)
  string(JSON _out_dir GET "${_qs_json}" targets ${_i} out_dir)
  string(JSON _title GET "${_qs_json}" targets ${_i} title)
  foreach(_kind sources headers)
    set(_${_kind} "")
    string(JSON _n LENGTH "${_qs_json}" targets ${_i} c_build ${_kind})
    math(EXPR _n_last "${_n} - 1")
    foreach(_j RANGE ${_n_last})
      string(JSON _file GET "${_qs_json}" targets ${_i} c_build ${_kind} ${_j})
      list(APPEND _${_kind} "${CMAKE_CURRENT_SOURCE_DIR}/${_file}")
    endforeach()
  endforeach()
  list(APPEND QUATSPEC_LIBRARIES ${_lib})
  set(QUATSPEC_TITLE_${_lib} "${_title}")
  set(QUATSPEC_HEADERS_${_lib} ${_headers})

  # compiled once, position-independent, linked into each flavour of the library
  add_library(${_lib}_objects OBJECT ${_sources})
  set_target_properties(${_lib}_objects PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${_lib}_objects PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/generated/${_out_dir}")
  if(QUATSPEC_HAVE_FP_CONTRACT_OFF)
    target_compile_options(${_lib}_objects PRIVATE -ffp-contract=off)
  endif()

  if(SKBUILD)
    # for ctypes: a plain libL.so in the package, no version suffix, no symlinks (wheels
    # cannot hold them)
    add_library(${_lib}_python MODULE $<TARGET_OBJECTS:${_lib}_objects>)
    set_target_properties(${_lib}_python PROPERTIES OUTPUT_NAME ${_lib} PREFIX "lib")
    if(QUATSPEC_LIBM)
      target_link_libraries(${_lib}_python PRIVATE m)
    endif()
    install(TARGETS ${_lib}_python LIBRARY DESTINATION "${SKBUILD_PLATLIB_DIR}/${SKBUILD_PROJECT_NAME}")
    continue()
  endif()

  add_library(${_lib} SHARED $<TARGET_OBJECTS:${_lib}_objects>)
  add_library(${_lib}_static STATIC $<TARGET_OBJECTS:${_lib}_objects>)
  set_target_properties(${_lib} PROPERTIES
    OUTPUT_NAME ${_lib} VERSION ${PROJECT_VERSION} SOVERSION ${QUATSPEC_SOVERSION} EXPORT_NAME ${_lib})
  set_target_properties(${_lib}_static PROPERTIES OUTPUT_NAME ${_lib} EXPORT_NAME ${_lib}_static)
  foreach(_t ${_lib} ${_lib}_static)
    target_include_directories(${_t} PUBLIC
      "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/generated/${_out_dir}>"
      "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    if(QUATSPEC_LIBM)
      # PRIVATE: the static library's export still carries it ($<LINK_ONLY:m>)
      target_link_libraries(${_t} PRIVATE m)
    endif()
  endforeach()
  # the names a consumer's find_package(quatspec) gives, also inside this build (add_subdirectory)
  add_library(quatspec::${_lib} ALIAS ${_lib})
  add_library(quatspec::${_lib}_static ALIAS ${_lib}_static)
endforeach()

if(SKBUILD)
  return()
endif()

# ------------------------------------------------------------------------------ install
include(CMakePackageConfigHelpers)
set(_qs_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/quatspec")
foreach(_lib ${QUATSPEC_LIBRARIES})
  install(TARGETS ${_lib} ${_lib}_static EXPORT quatspecTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${QUATSPEC_HEADERS_${_lib}} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # the pkg-config file: the same template `make install` fills (generated/install/),
  # relocatable (${pcfiledir}) because `cmake --install --prefix P` picks the prefix after
  # this file is configured
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(PREFIX "${CMAKE_INSTALL_PREFIX}")
    set(LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
    set(INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
  else()
    file(RELATIVE_PATH _qs_up "/_/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/_")
    string(REGEX REPLACE "/$" "" _qs_up "${_qs_up}")
    set(PREFIX "\${pcfiledir}/${_qs_up}")
    set(LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
    set(INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
  set(VERSION "${PROJECT_VERSION}")
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/generated/install/${_lib}.pc.in"
                 "${CMAKE_CURRENT_BINARY_DIR}/${_lib}.pc" @ONLY)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/${_lib}.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
endforeach()
install(EXPORT quatspecTargets NAMESPACE quatspec:: DESTINATION "${_qs_cmake_dir}")
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/quatspecConfig.cmake.in" [=[
@PACKAGE_INIT@
# quatspec::<library> (shared) and quatspec::<library>_static for each of: @QUATSPEC_LIBRARIES@
include("${CMAKE_CURRENT_LIST_DIR}/quatspecTargets.cmake")
check_required_components(quatspec)
]=])
configure_package_config_file("${CMAKE_CURRENT_BINARY_DIR}/quatspecConfig.cmake.in"
                              "${CMAKE_CURRENT_BINARY_DIR}/quatspecConfig.cmake"
                              INSTALL_DESTINATION "${_qs_cmake_dir}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/quatspecConfigVersion.cmake"
                                 COMPATIBILITY ${_qs_compatibility})
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/quatspecConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/quatspecConfigVersion.cmake"
        DESTINATION "${_qs_cmake_dir}")
