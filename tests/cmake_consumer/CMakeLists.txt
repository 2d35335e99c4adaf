# A downstream C++ project using the installed dpsym, the way users do:
# with find_package(dpsym) and the dpsym::dpsym target, and with pkg-config.
cmake_minimum_required(VERSION 3.16)
project(dpsym_consumer LANGUAGES CXX)

find_package(dpsym 0.1 REQUIRED)
add_executable(consumer_cmake consumer.cpp)
target_link_libraries(consumer_cmake PRIVATE dpsym::dpsym)

find_package(PkgConfig REQUIRED)
pkg_check_modules(DPSYM REQUIRED IMPORTED_TARGET dpsym)
add_executable(consumer_pkgconfig consumer.cpp)
target_link_libraries(consumer_pkgconfig PRIVATE PkgConfig::DPSYM)
target_compile_features(consumer_pkgconfig PRIVATE cxx_std_17)

add_executable(motion_cmake motion.cpp)
target_link_libraries(motion_cmake PRIVATE dpsym::dpsym)

add_executable(tracker_cmake tracker.cpp)
target_link_libraries(tracker_cmake PRIVATE dpsym::dpsym)

add_executable(localisation_cmake localisation.cpp)
target_link_libraries(localisation_cmake PRIVATE dpsym::dpsym)

enable_testing()
add_test(NAME worked_example_cmake COMMAND consumer_cmake)
add_test(NAME motion_from_raw_frames_cmake COMMAND motion_cmake)
add_test(NAME bearing_tracker_cmake COMMAND tracker_cmake)
add_test(NAME place_map_cmake COMMAND localisation_cmake)
add_test(NAME worked_example_pkgconfig COMMAND consumer_pkgconfig)
