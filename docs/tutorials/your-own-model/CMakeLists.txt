cmake_minimum_required(VERSION 3.24)
project(lunar_perturbation LANGUAGES CXX)

find_package(sens 0.1 CONFIG REQUIRED)
sens_add_model_plugin(lunar_perturbation HEADER lunar_perturbation.hpp TYPE tutorial::LunarPerturbation)
