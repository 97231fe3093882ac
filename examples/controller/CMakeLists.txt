# A robot's speed controller built against the installed package (docs/install.md):
#   cmake -S examples/controller -B build-controller -DCMAKE_PREFIX_PATH=<the install prefix>
#   cmake --build build-controller
#   build-controller/dsr-controller [STEPS]
cmake_minimum_required(VERSION 3.16)
project(dsr_controller_example LANGUAGES CXX)

find_package(DsrConsensus 1.0 CONFIG REQUIRED)

add_executable(dsr-controller main.cpp)
target_link_libraries(dsr-controller PRIVATE DsrConsensus::core)
target_compile_features(dsr-controller PRIVATE cxx_std_17)
target_compile_definitions(dsr-controller PRIVATE DSR_PACKAGE_VERSION="${DsrConsensus_VERSION}")
