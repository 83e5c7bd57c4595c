// SPDX-License-Identifier: MIT
#pragma once

#include "dsaam/transport_registry.hpp"

namespace dsaam {

/// Every transport of this build, by name, in the build's order: "inproc", then those of one
/// node per process that were built ("lcm" always; "dds" and "ros1" when Cyclone DDS and
/// roscpp were found). A transport that was not built is not there.
const TransportRegistry& transports();

}  // namespace dsaam
