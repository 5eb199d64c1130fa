# A CMake host of the installed C library (tests/packaging/run.sh): finds the package with
# CMAKE_PREFIX_PATH=PREFIX and builds examples/c/minimal.c against the shared and the static
# imported target. CAPSULE_LBM_VERSION is the version asked of find_package.
cmake_minimum_required(VERSION 3.13)
project(capsule_lbm_cmake_host C)
set(CAPSULE_LBM_VERSION "1.0" CACHE STRING "version asked of find_package(capsule_lbm)")
find_package(capsule_lbm ${CAPSULE_LBM_VERSION} REQUIRED)
set(minimal ${CMAKE_CURRENT_SOURCE_DIR}/../../../examples/c/minimal.c)
add_executable(minimal_shared ${minimal})
target_link_libraries(minimal_shared PRIVATE capsule_lbm::capsule_lbm)
add_executable(minimal_static ${minimal})
target_link_libraries(minimal_static PRIVATE capsule_lbm::capsule_lbm_static)
