# A stand-alone project that uses an installed probekit the way an engine would.
cmake_minimum_required(VERSION 3.25)
project(probekit_consumer LANGUAGES CXX)
find_package(probekit REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE probekit::runtime probekit::hdr)
