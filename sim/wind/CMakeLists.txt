# SPDX-License-Identifier: MIT
# sim/wind: the true wind of the cloud mission (thesis 1.4.1.1): a seeded analytic cumulus,
# gridded fields read from NetCDF (so an LES plugs in unchanged), and `skyobs windfield`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET GLOBAL netcdf)

skyobs_add_library(sim_wind ALIAS skyobs::sim_wind
  SOURCES
    src/child_process.cpp
    src/cumulus_config.cpp
    src/cumulus_wind_field.cpp
    src/gridded_wind_field.cpp
    src/netcdf_classic_header.cpp
    src/netcdf_export.cpp
    src/wind_field_loader.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp skyobs::config
  PRIVATE_DEPS skyobs::sim_random PkgConfig::NETCDF fmt::fmt)

skyobs_add_command(windfield
  SOURCES tools/windfield_main.cpp
  DEPS skyobs::sim_wind CLI11::CLI11 fmt::fmt)
