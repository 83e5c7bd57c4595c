// SPDX-License-Identifier: MIT
#pragma once

#include <string>

namespace dsaam {

/// Writes `line` and a newline to standard error in one write(2) call.
///
/// Several DSAAM processes started by one parent often share its stderr pipe, and
/// std::cerr is unbuffered: a message built with `<<` reaches the pipe in pieces that
/// interleave with another process's pieces. A single write of a line shorter than
/// PIPE_BUF (4096 bytes) is atomic on a pipe, so lines logged through here stay whole
/// and readable (and tests can search them). Longer lines are written in full, in as
/// many calls as the kernel takes, without that guarantee.
void log_line(std::string line);

}  // namespace dsaam
