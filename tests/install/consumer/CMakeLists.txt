# A tiny project that uses an installed ewa through find_package (tests/install/install_test.sh).
cmake_minimum_required(VERSION 3.18)
project(ewa_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ewa REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ewa::ewa)
