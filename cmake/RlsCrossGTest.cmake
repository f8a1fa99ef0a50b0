# GoogleTest for cross builds. The host's libgtest is built for the host CPU, so a cross build
# compiles GoogleTest from Debian's source package (/usr/src/googletest, no network) with the
# cross compiler and names its targets the way find_package(GTest) would.
set(RLS_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources for cross builds")
if(NOT EXISTS ${RLS_GTEST_SOURCE_DIR}/CMakeLists.txt)
  message(FATAL_ERROR "cross build needs GoogleTest sources in ${RLS_GTEST_SOURCE_DIR} "
                      "(Debian: apt-get install googletest) or -DRLS_GTEST_SOURCE_DIR=...")
endif()
set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
# EXCLUDE_FROM_ALL: only what the test binaries link gets built; its warnings are not ours.
add_subdirectory(${RLS_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
if(NOT TARGET GTest::gtest)
  add_library(GTest::gtest ALIAS gtest)
  add_library(GTest::gtest_main ALIAS gtest_main)
endif()
