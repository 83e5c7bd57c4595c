// SPDX-License-Identifier: MIT
#include "dsaam/apps/cli.hpp"

int main(int argc, char** argv) {
  return dsaam::apps::main(argc, argv);
}
