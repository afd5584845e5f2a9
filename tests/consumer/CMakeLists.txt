# SPDX-License-Identifier: MIT
# A consumer of an installed quatspec through its CMake package (tests/test_packaging.py):
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=<prefix> -DQUATSPEC_EXPECTED_VERSION=x.y.z
cmake_minimum_required(VERSION 3.19)
project(quatspec_consumer LANGUAGES C)

find_package(quatspec ${QUATSPEC_EXPECTED_VERSION} EXACT REQUIRED)

# consumer (shared library) and consumer_static
foreach(_flavour "" "_static")
  add_executable(consumer${_flavour} consumer.c)
  target_link_libraries(consumer${_flavour} PRIVATE quatspec::quatspec${_flavour})
  set_target_properties(consumer${_flavour} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(consumer${_flavour} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endforeach()
