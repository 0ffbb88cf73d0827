# A program that uses sens as a library, built against an installed sens:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<sens prefix> && cmake --build build
# sens::core brings the headers, libsens, C++20, -ffp-contract=off, Eigen and fmt.
cmake_minimum_required(VERSION 3.24)
project(stm_program LANGUAGES CXX)

find_package(sens 0.1 CONFIG REQUIRED)
add_executable(stm_program main.cpp)
target_link_libraries(stm_program PRIVATE sens::core)
