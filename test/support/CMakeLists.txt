# SPDX-License-Identifier: MIT
# What several test folders share.
#   skyobs_test_ros_master   a roscore of the test's own (ros_master.hpp)
add_library(skyobs_test_ros_master STATIC ros_master.cpp)
target_include_directories(skyobs_test_ros_master PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
skyobs_target_flags(skyobs_test_ros_master)
