# CMake generated Testfile for 
# Source directory: /work/main/test/dsaam
# Build directory: /work/main/build/test/dsaam
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
