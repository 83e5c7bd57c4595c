# CMake generated Testfile for 
# Source directory: /work/main
# Build directory: /work/main/build
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
subdirs("dsaam")
subdirs("msgs")
subdirs("firmware")
subdirs("sim")
subdirs("ground_station")
subdirs("launch")
subdirs("tools")
subdirs("test")
