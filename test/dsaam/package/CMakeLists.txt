# SPDX-License-Identifier: MIT
# A project outside skyobs that uses an installed DSAAM (test dsaam_find_package).
cmake_minimum_required(VERSION 3.25)
project(dsaam_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(dsaam REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dsaam::dsaam)
