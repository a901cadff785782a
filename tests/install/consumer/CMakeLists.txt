# Another project using an installed lbdem: find_package(lbdem) and lbdem::lbdem (tests/install).
cmake_minimum_required(VERSION 3.25)
project(lbdem_consumer LANGUAGES C CXX)
find_package(lbdem 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lbdem::lbdem)
