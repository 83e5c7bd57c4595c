# CMake generated Testfile for 
# Source directory: /work/main/firmware
# Build directory: /work/main/build/firmware
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
