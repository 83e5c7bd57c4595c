// SPDX-License-Identifier: MIT
// The target that builds the tests' precompiled header (skyobs_use_test_pch in
// SkyobsHelpers.cmake); it is never run.
int main() {
  return 0;
}
