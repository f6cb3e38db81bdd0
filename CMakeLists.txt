cmake_minimum_required(VERSION 3.25)

project(accrete VERSION 0.1.0 DESCRIPTION "Support-free multi-axis print planning" LANGUAGES C CXX)

option(ACCRETE_BUILD_APP "Build the accrete command-line and GUI application" ON)
option(ACCRETE_BUILD_TESTS "Build the unit, property and screenshot tests" ON)
option(ACCRETE_WITH_EGL "Build the headless EGL rendering context" ON)
option(ACCRETE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ACCRETE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; use with ACCRETE_SANITIZE)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(ACCRETE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings apply to our own targets only (see accrete_set_warnings), never to CGAL or Eigen.
function(accrete_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(core)

if(ACCRETE_BUILD_APP OR ACCRETE_BUILD_TESTS)
  add_subdirectory(shaders)
  add_subdirectory(render)
endif()

if(ACCRETE_BUILD_APP)
  add_subdirectory(app)
endif()

if(ACCRETE_BUILD_TESTS OR ACCRETE_FUZZ)
  enable_testing()
endif()
if(ACCRETE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ACCRETE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
