# kdswap: distributed sort-last volume renderer (k-d bricks, OSMesa slicing, binary swap).
cmake_minimum_required(VERSION 3.20)
project(kdswap LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KDSWAP_WERROR "Treat warnings as errors" OFF)
set(KDSWAP_SANITIZE "" CACHE STRING "Sanitizers to enable: address, undefined, or address,undefined")

find_package(MPI REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(kdswap_warnings INTERFACE)
target_compile_options(kdswap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${KDSWAP_WERROR}>:-Werror>)
if(KDSWAP_SANITIZE)
    target_compile_options(kdswap_warnings INTERFACE -fsanitize=${KDSWAP_SANITIZE}
                           -fno-omit-frame-pointer)
    target_link_options(kdswap_warnings INTERFACE -fsanitize=${KDSWAP_SANITIZE})
endif()

# Core library: volumes, readers, k-d tree, resampling, transfer functions, cameras, images.
# Knows nothing of MPI or OpenGL.
file(GLOB KDSWAP_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(kdswap_core STATIC ${KDSWAP_CORE_SOURCES})
target_include_directories(kdswap_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kdswap_core PUBLIC glm::glm PRIVATE kdswap_warnings OpenEXR::OpenEXR
                      PNG::PNG ZLIB::ZLIB nlohmann_json::nlohmann_json)

# Compositor: serial reference and binary swap, MPI behind a thin communicator seam. No GL.
file(GLOB KDSWAP_COMPOSITOR_SOURCES CONFIGURE_DEPENDS compositor/*.cpp)
add_library(kdswap_compositor STATIC ${KDSWAP_COMPOSITOR_SOURCES})
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
target_link_libraries(kdswap_compositor PUBLIC kdswap_core MPI::MPI_CXX PRIVATE kdswap_warnings
                      PkgConfig::LZ4)

# Node: every OpenGL/OSMesa type lives here.
file(GLOB KDSWAP_NODE_SOURCES CONFIGURE_DEPENDS node/*.cpp)
add_library(kdswap_node STATIC ${KDSWAP_NODE_SOURCES})
target_link_libraries(kdswap_node PUBLIC kdswap_core PRIVATE kdswap_warnings PkgConfig::OSMESA)
target_compile_definitions(kdswap_node PRIVATE GL_GLEXT_PROTOTYPES)

# Host: command line, scene files, frame loop, output.
file(GLOB KDSWAP_HOST_SOURCES CONFIGURE_DEPENDS host/*.cpp)
list(FILTER KDSWAP_HOST_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(kdswap_host STATIC ${KDSWAP_HOST_SOURCES})
target_link_libraries(kdswap_host PUBLIC kdswap_core kdswap_compositor kdswap_node
                      PRIVATE kdswap_warnings nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(kdswap_host PRIVATE
                           KDSWAP_PRESET_DIR="${PROJECT_SOURCE_DIR}/presets")

# Optional: IceT (Debian's paraview-dev headers, ParaView's IceT 2.2 libraries) as the reference
# compositor for `kdswap bench composite --vs-icet`. Off by default; CI does not use it.
option(KDSWAP_WITH_ICET "Compare with IceT (needs Debian's paraview-dev)" OFF)
if(KDSWAP_WITH_ICET)
    find_path(ICET_INCLUDE_DIR IceTMPI.h PATHS /usr/include/paraview-5.11/vtkicet/src/include
              PATH_SUFFIXES paraview-5.11/vtkicet/src/include)
    find_library(ICET_CORE_LIBRARY NAMES vtkIceTCore-pv5.11 libvtkIceTCore-pv5.11.so.5.11)
    find_library(ICET_MPI_LIBRARY NAMES vtkIceTMPI-pv5.11 libvtkIceTMPI-pv5.11.so.5.11)
    if(NOT ICET_INCLUDE_DIR OR NOT ICET_CORE_LIBRARY OR NOT ICET_MPI_LIBRARY)
        message(FATAL_ERROR "KDSWAP_WITH_ICET=ON needs IceT: IceT.h/IceTMPI.h (found: "
                "${ICET_INCLUDE_DIR}), libvtkIceTCore-pv5.11 (${ICET_CORE_LIBRARY}) and "
                "libvtkIceTMPI-pv5.11 (${ICET_MPI_LIBRARY}); install them with "
                "scripts/setup.sh --with-icet (Debian 12: apt-get install paraview-dev paraview)")
    endif()
    file(GLOB KDSWAP_ICET_SOURCES CONFIGURE_DEPENDS compositor/icet/*.cpp)
    add_library(kdswap_icet STATIC ${KDSWAP_ICET_SOURCES})
    # IceT's headers are C and not ours: include them as system headers (no warnings).
    target_include_directories(kdswap_icet SYSTEM PRIVATE ${ICET_INCLUDE_DIR})
    target_link_libraries(kdswap_icet PUBLIC kdswap_compositor MPI::MPI_CXX
                          PRIVATE kdswap_warnings ${ICET_MPI_LIBRARY} ${ICET_CORE_LIBRARY})
    target_compile_definitions(kdswap_icet PUBLIC KDSWAP_WITH_ICET=1)
    target_link_libraries(kdswap_host PUBLIC kdswap_icet)
endif()

add_executable(kdswap host/main.cpp)
target_link_libraries(kdswap PRIVATE kdswap_host kdswap_warnings)

include(CTest)
if(BUILD_TESTING)
    add_subdirectory(tests)
endif()
