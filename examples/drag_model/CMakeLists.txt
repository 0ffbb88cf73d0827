# A model plugin built against an installed sens, as a user outside the tree builds one:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<sens prefix> && cmake --build build
# gives build/sens-model-drag.so (`cmake --install build` puts it into <prefix>/lib/sens/plugins).
cmake_minimum_required(VERSION 3.24)
project(drag_model LANGUAGES CXX)

find_package(sens 0.1 CONFIG REQUIRED)
sens_add_model_plugin(drag HEADER drag.hpp TYPE example::Drag)
