# A user of the DDS layer: find_package(DsrConsensus COMPONENTS dds) and DsrConsensus::dds, built
# by install_test.sh against the installed prefix.
cmake_minimum_required(VERSION 3.16)
project(dsr_dds_component LANGUAGES CXX)
find_package(DsrConsensus 1.0 CONFIG REQUIRED COMPONENTS dds)
add_executable(uses-dds main.cpp)
target_link_libraries(uses-dds PRIVATE DsrConsensus::dds)
target_compile_features(uses-dds PRIVATE cxx_std_17)
