# SPDX-License-Identifier: MIT
skyobs_add_test(sim_ground_test
  SOURCES crop_field_ground_test.cpp image_ground_test.cpp
  DEPS skyobs::sim_ground opencv_imgproc opencv_imgcodecs
  LABELS unit)
