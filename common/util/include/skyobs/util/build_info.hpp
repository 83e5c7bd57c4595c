// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

namespace skyobs::util {

/// The build of this executable: "skyobs VERSION COMMIT", where COMMIT is the source commit
/// at build time, followed by "+changes.HASH" when the tree had uncommitted changes
/// ("unknown" outside a git checkout). Processes of one DSAAM run must show the same build.
const std::string& build_text();
/// hash_name-style 64-bit FNV-1a of build_text(): the build's identity in a run's presence.
std::uint64_t build_id();

}  // namespace skyobs::util
