cmake_minimum_required(VERSION 3.25)
# Line tables only (-g1): backtraces keep file:line, and the build takes ~25 % less CPU than with -g.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags of RelWithDebInfo builds")
project(spt VERSION 0.1.0 LANGUAGES CXX)

# spt: semi-procedural textures (PPTBF structure + GPU pyramid synthesis) on Vulkan compute.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)          # -std=c++20, not gnu++20: no implicit FMA contraction
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SPT_WERROR "Treat warnings as errors" OFF)
option(SPT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SPT_BUILD_VIEWER "Build the GLFW + Dear ImGui viewer" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
if(SPT_WERROR)
  add_compile_options(-Werror)
endif()
if(SPT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan REQUIRED)
# OpenImageIO through pkg-config: Debian 12's CMake config names /usr/include/opencv4 even
# when OpenCV is not installed, which breaks the generate step.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(glm REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
# FLANN (libflann-dev): the synthesis uses its header-only kd-tree (engine/synthesis/patch_index),
# whose index classes call LZ4 (for saving indexes), so liblz4 is linked, not libflann_cpp.
# Not through FLANN's own CMake package: Debian's links libflann_cpp_s.a whole-archive.
find_path(FLANN_INCLUDE_DIR flann/algorithms/kdtree_single_index.h)
pkg_check_modules(LZ4 IMPORTED_TARGET liblz4)
if(NOT FLANN_INCLUDE_DIR OR NOT LZ4_FOUND)
  message(FATAL_ERROR "FLANN headers or liblz4 not found: install libflann-dev (it brings liblz4-dev), "
                      "e.g. with scripts/bootstrap.sh")
endif()
add_library(spt_flann INTERFACE)
target_include_directories(spt_flann SYSTEM INTERFACE ${FLANN_INCLUDE_DIR})
target_link_libraries(spt_flann INTERFACE PkgConfig::LZ4)

# The version, once: project(VERSION) → a generated header (spt --version, recipes, reports).
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/spt_version.h @ONLY)
include_directories(${PROJECT_BINARY_DIR}/generated)

add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(estimator)
add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
