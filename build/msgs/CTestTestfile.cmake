# CMake generated Testfile for 
# Source directory: /work/main/msgs
# Build directory: /work/main/build/msgs
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
