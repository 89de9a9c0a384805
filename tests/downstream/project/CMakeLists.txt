cmake_minimum_required(VERSION 3.22)
project(downstream_sail LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sailsim CONFIG REQUIRED)
add_executable(downstream_sail main.cpp)
target_link_libraries(downstream_sail PRIVATE sail::simbody_sail)
# The former names of two components stay usable for one more release (issue 14 item 9 renamed
# them; deprecated in the README, removed with this program in the next release).
add_executable(downstream_former_names former_names.cpp)
target_link_libraries(downstream_former_names PRIVATE sail::control sail::fem)  # former names
# The geometry core on its own (no Simbody in its link interface).
add_executable(downstream_geometry_only geometry_only.cpp)
target_link_libraries(downstream_geometry_only PRIVATE sail::geometry)
