# SPDX-License-Identifier: MIT
# DSAAM: decentralised time management (thesis ch. 2). Reusable on its own: it depends on
# no skyobs code, and installs a CMake package so another project can find_package(dsaam).
