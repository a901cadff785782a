# Another project using an installed lbdem: find_package(lbdem) and lbdem::lbdem (tests/install).
# C++ only: the package must not need the C language (HDF5 is C).
cmake_minimum_required(VERSION 3.25)
project(consumer CXX)
find_package(lbdem 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lbdem::lbdem)
