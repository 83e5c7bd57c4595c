# CMake generated Testfile for 
# Source directory: /work/main/ground_station
# Build directory: /work/main/build/ground_station
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
