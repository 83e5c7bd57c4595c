# CMake generated Testfile for 
# Source directory: /work/main/dsaam/apps
# Build directory: /work/main/build/dsaam/apps
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
