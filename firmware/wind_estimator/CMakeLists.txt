# SPDX-License-Identifier: MIT
# On-board wind estimation: wind triangle + Kalman filter, and the thesis' ideal sampling.
skyobs_add_library(skyobs_wind_estimator ALIAS skyobs::wind_estimator
  SOURCES src/wind_estimator.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::math)
