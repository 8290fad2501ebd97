# Using seamgen from another project's build, through its installed CMake
# package:
#
#   cmake -S seamgen -B build && cmake --build build --target seamgen_api
#   cmake --install build --component seamgen_dev --prefix /opt/seamgen
#   cmake -S seamgen/apps/examples/embed -B embed-build -DCMAKE_PREFIX_PATH=/opt/seamgen
#   cmake --build embed-build && embed-build/embed_example
#
# Only libseamgen and its headers are needed; none of seamgen's own
# dependencies (Highway, TBB, Eigen, OpenMesh) show up in this build.
cmake_minimum_required(VERSION 3.16)
project(seamgen_embed_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(seamgen 0.1 CONFIG REQUIRED)

add_executable(embed_example main.cc)
target_link_libraries(embed_example PRIVATE seamgen::seamgen)
