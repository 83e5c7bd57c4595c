// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "skyobs/sim/wind/gridded_wind_field.hpp"
#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::sim {

/// Parses a grid specification "X0:X1:DX,Y0:Y1:DY,Z0:Z1:DZ,T0:T1:DT" (m, m, m, s): each
/// axis is X0, X0 + DX, ... up to X1 included when (X1 - X0) / DX is an integer (within
/// 1e-9 of a step), else up to the last point below X1.
/// @throws std::invalid_argument naming the axis and the part of the text that is wrong
///         (not 4 axes, not 3 numbers, DX <= 0, X1 <= X0, fewer than 2 points, more than
///         100 million points in all).
GridAxes parse_grid_spec(const std::string& spec);

/// How export_netcdf() stores the file: NetCDF-4 (HDF5), or NetCDF classic with 64-bit
/// offsets, for tools that read only the classic formats.
enum class NetcdfFormat { kNetcdf4, kClassic };

/// Samples a field on a grid and writes it as NetCDF (NetCDF-4 by default) in the layout
/// load_netcdf_wind_field() reads: dimensions (time, z, y, x), double coordinate variables
/// with `units`, double u, v, w [m/s]. The values are written one time slice at a time, so
/// memory stays at one slice.
/// @param description stored in the global attribute `skyobs_source` (e.g. the config YAML).
/// @throws std::runtime_error "<path>: ..." if the file cannot be written; whatever
///         field.wind() throws.
void export_netcdf(const WindField& field, const GridAxes& axes, const std::string& path,
                   const std::string& description, NetcdfFormat format = NetcdfFormat::kNetcdf4);

}  // namespace skyobs::sim
