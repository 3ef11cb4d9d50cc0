# A program outside tangible's tree that uses the installed library (tests/install).
cmake_minimum_required(VERSION 3.25)
project(tangible_consumer LANGUAGES CXX)
find_package(tangible 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
target_link_libraries(consumer PRIVATE tangible::tangible)
