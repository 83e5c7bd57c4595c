# CMake generated Testfile for 
# Source directory: /work/main/dsaam
# Build directory: /work/main/build/dsaam
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
subdirs("apps")
