# A program outside the fdcosim tree, built against the installed package:
# what a user who embeds a solver or writes a new participant writes.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<fdcosim install prefix>
cmake_minimum_required(VERSION 3.19)
project(fdcosim_example_participant LANGUAGES CXX)

find_package(fdcosim 0.1 REQUIRED)

add_executable(example_participant main.cpp)
target_link_libraries(example_participant PRIVATE fdcosim::dem fdcosim::fe fdcosim::protocol)
