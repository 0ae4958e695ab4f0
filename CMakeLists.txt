# chainlab: behaviour-chaining campaigns (Bongard 2008) on ODE, at campaign scale.
cmake_minimum_required(VERSION 3.25)
project(chainlab VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Results must not change with optimisation flags: no fused multiply-add contraction.
add_compile_options(-ffp-contract=off -Wall -Wextra)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)   # Debian's ODE ships no CMake package
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(cppzmq REQUIRED)
find_package(Protobuf REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)

option(CHAINLAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CHAINLAB_BUILD_BENCH "Build the Google Benchmark programs" ON)

# The architecture, as targets (README "Where things are"):
#   common <- proto <- worker;  common <- campaign <- store <- dashboard;
#   {proto, campaign, store} <- master;  everything <- cli.
include(cmake/architecture.cmake)
add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(worker)
add_subdirectory(campaign)
add_subdirectory(store)
add_subdirectory(master)
add_subdirectory(dashboard)
add_subdirectory(cli)
add_subdirectory(deploy/bundle)

if(CHAINLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CHAINLAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The analysis scripts are installed by cli/CMakeLists.txt (with the chainlab executable).
