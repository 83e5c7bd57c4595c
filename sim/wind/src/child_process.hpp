// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace skyobs::sim {

/// Runs `produce` in a child process (fork) under a CPU-time limit and returns the bytes it
/// returned (at most max_bytes). What it throws is thrown here as std::runtime_error with the
/// same text (at most 64 KiB of it). If the
/// child dies instead (a signal: a crash, its CPU limit, or `wall_seconds` passed without an
/// answer, after which it is killed), std::runtime_error says how, starting with `what`.
///
/// Why: a third-party reader of a file format (libhdf5 under NetCDF-4) can loop or crash on a
/// corrupt file, found by mutating files; a child process keeps that from hanging or killing
/// the caller. The limits are a safety net, not part of any result: a file that reads reads
/// to the same bits in the child as it would in process.
std::string run_in_child(const std::function<std::string()>& produce, const std::string& what,
                         double cpu_seconds, double wall_seconds, std::size_t max_bytes);

}  // namespace skyobs::sim
