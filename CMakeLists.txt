cmake_minimum_required(VERSION 3.25)
project(dsr_consensus VERSION 1.0.0 LANGUAGES CXX
        DESCRIPTION "Accelerated consensus through delayed self reinforcement, over Fast DDS")

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are refused: use cmake -S . -B build")
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)

add_library(dsr_warnings INTERFACE)
target_compile_options(dsr_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)
# Clang checks the locking that sync/ annotates (docs/concurrency.md): a field touched without
# the mutex that GUARDS it, or a function called without the one it REQUIRES, fails the build.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(dsr_warnings INTERFACE -Wthread-safety -Werror=thread-safety)
endif()

# -DDSR_SANITIZE=thread: ThreadSanitizer on everything this project compiles (scripts/test-tsan.sh).
set(DSR_SANITIZE "" CACHE STRING "Sanitizer for the whole build: empty or thread")
set_property(CACHE DSR_SANITIZE PROPERTY STRINGS "" thread)
if(DSR_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT DSR_SANITIZE STREQUAL "")
  message(FATAL_ERROR "DSR_SANITIZE=${DSR_SANITIZE}: only thread (or empty) is known")
endif()

# The fuzz build instruments everything it compiles, the libraries under test included.
option(DSR_FUZZ "Build the libFuzzer targets of fuzz/ (clang; ASan and UBSan everywhere)" OFF)
if(DSR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DSR_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake ... -DDSR_FUZZ=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

add_subdirectory(sync)
add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(config)
add_subdirectory(cli)
add_subdirectory(sweep)
add_subdirectory(sim)
add_subdirectory(support)

option(DSR_WITH_DDS "Build the Fast DDS agent, source and monitor programs" ON)
if(DSR_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  add_subdirectory(idl)
  add_subdirectory(dds)
  add_subdirectory(node)
  add_subdirectory(agent)
  add_subdirectory(source)
  add_subdirectory(monitor)
  add_subdirectory(bench)
endif()

if(DSR_FUZZ)
  add_subdirectory(fuzz)
endif()

# Under TSan every executable gets sync/src/tsan_clocklock.cpp: Fast DDS's timed mutexes are then
# seen by TSan (the file says how).
if(DSR_SANITIZE STREQUAL "thread")
  add_library(dsr_tsan_clocklock OBJECT sync/src/tsan_clocklock.cpp)
  function(dsr_link_clocklock directory)
    get_property(targets DIRECTORY ${directory} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target ${targets})
      get_target_property(type ${target} TYPE)
      if(type STREQUAL "EXECUTABLE")
        target_link_libraries(${target} PRIVATE dsr_tsan_clocklock)
      endif()
    endforeach()
    get_property(subdirectories DIRECTORY ${directory} PROPERTY SUBDIRECTORIES)
    foreach(subdirectory ${subdirectories})
      dsr_link_clocklock(${subdirectory})
    endforeach()
  endfunction()
endif()

# cmake --install, the exported CMake package DsrConsensus, man pages and cpack -G DEB.
include(cmake/install.cmake)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# The Python module dsr_consensus (python/, docs/python.md): skipped where pybind11 is absent.
option(DSR_WITH_PYTHON "Build the Python module dsr_consensus (pybind11)" ON)
if(DSR_WITH_PYTHON)
  add_subdirectory(python)
endif()

if(DSR_SANITIZE STREQUAL "thread")
  dsr_link_clocklock(${PROJECT_SOURCE_DIR})
endif()
