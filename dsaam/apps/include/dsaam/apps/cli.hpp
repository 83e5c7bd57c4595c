// SPDX-License-Identifier: MIT
#pragma once

namespace dsaam::apps {

/// The `dsaam` command line (also `skyobs dsaam ...`):
///   run TOPOLOGY.yaml [--executor threads|single]   synthetic run of any topology
///   planets [--stop TICKS] [--queue N] [--executor threads|single]   appendix 2.A benchmark
///   generate --seed N                               print a random well-formed topology
/// Returns the process exit code; errors go to stderr with the reason.
int main(int argc, char** argv);

}  // namespace dsaam::apps
