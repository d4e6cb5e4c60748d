# A stand-alone project that uses an installed stamp, exactly as a user's project would.
cmake_minimum_required(VERSION 3.16)
project(stamp_consumer LANGUAGES CXX)
find_package(stamp CONFIG REQUIRED)
add_executable(stamp_consumer main.cpp)
target_link_libraries(stamp_consumer PRIVATE stamp::ompl_st)
