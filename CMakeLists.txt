cmake_minimum_required(VERSION 3.16)
project(radsearch VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release by default)" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RADSEARCH_NATIVE "Optimise for the building machine's CPU (-march=native). Turn off for binaries that must run on other x86-64 machines." ON)
option(RADSEARCH_BUILD_TESTS "Build the unit tests and benchmarks" ON)
option(RADSEARCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (any undefined behaviour aborts), for running the tests" OFF)

add_compile_options(-Wall -Wextra)
# What --version and the servers' start-up lines print.
add_compile_definitions(RADSEARCH_VERSION="${PROJECT_VERSION}")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics headers when
  # Eigen is inlined with -march=native (a known false positive in avx512fintrin.h).
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(RADSEARCH_NATIVE)
  add_compile_options(-march=native)
endif()
if(RADSEARCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(absl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# gRPC and Protobuf (Debian ships no protobuf-config.cmake: module mode).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)
# Shared state of a fleet (Redis) and the servers' metrics (Prometheus).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
find_package(prometheus-cpp CONFIG REQUIRED)

# Shipped area layouts (paper test areas) used by tools and tests by name.
set(RADSEARCH_LAYOUT_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models/layouts")

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(models)
add_subdirectory(server)
add_subdirectory(client)

# `cmake --install <build> [--prefix P]` (P = /usr/local by default): the binaries in P/bin,
# and in P/share/radsearch the shipped model store and layouts, which the installed binaries
# read (models/store/shipped_data.h), the API's .proto files for clients in other languages,
# and the systemd units. The folder names are fixed: the binaries find P/share from P/bin.
install(TARGETS radsearch radsearch-planner radsearch-trainer radsearch-lab radsearch-train
        RUNTIME DESTINATION bin)
install(DIRECTORY models/pretrained/ DESTINATION share/radsearch/pretrained)
install(DIRECTORY models/layouts/ DESTINATION share/radsearch/layouts FILES_MATCHING PATTERN "*.txt")
install(DIRECTORY proto/radsearch DESTINATION share/radsearch/proto FILES_MATCHING PATTERN "*.proto")
install(FILES deploy/systemd/radsearch-planner.service deploy/systemd/radsearch-trainer.service
        DESTINATION share/radsearch/systemd)
install(PROGRAMS deploy/seed-store.sh DESTINATION bin RENAME radsearch-seed-store)

if(RADSEARCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
