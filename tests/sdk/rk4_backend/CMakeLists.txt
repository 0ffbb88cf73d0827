# A backend plugin built against an installed sens (the SDK test, tests/sdk): build/sens-backend-rk4.so.
cmake_minimum_required(VERSION 3.24)
project(rk4_backend LANGUAGES CXX)

find_package(sens 0.1 CONFIG REQUIRED)
sens_add_backend_plugin(rk4 NAMESPACE sdk_test::rk4 HEADER rk4.hpp SOURCES rk4.cpp)
