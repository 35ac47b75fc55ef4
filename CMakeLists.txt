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
option(KDSWAP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(KDSWAP_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "KDSWAP_FUZZ needs clang: CC=clang CXX=clang++ (scripts/fuzz.sh)")
    endif()
    if(NOT KDSWAP_SANITIZE)
        set(KDSWAP_SANITIZE "fuzzer-no-link,address,undefined")
    endif()
endif()

find_package(MPI REQUIRED COMPONENTS CXX)
# kdswap calls MPI's C interface only: without Open MPI's deprecated C++ bindings, <mpi.h> is
# a small fraction of its cost a compile (docs/PERFORMANCE.md#why-the-code-is-as-it-is).
add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
# The reference NIfTI library (Debian's libnifti2-dev): qform quaternions to matrices and back.
# Found by hand: Debian 12's NIFTIConfig.cmake names /usr/lib/libznz.so.3.0.0, which the
# package installs under the multiarch folder instead.
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti/nifti2_io.h REQUIRED)
add_library(kdswap_nifti INTERFACE)
target_include_directories(kdswap_nifti INTERFACE ${NIFTI_INCLUDE_DIR}/nifti)
target_link_libraries(kdswap_nifti INTERFACE ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB m)
find_package(Threads REQUIRED)
# The viewer's HTTP/WebSocket server: Boost.Beast on Asio, header-only (Debian's libboost-dev).
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# JPEG frames for the viewer (Debian's libturbojpeg0-dev: the TurboJPEG API, SIMD encoders).
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
# --window: the desktop window (Debian's libsdl2-dev), drawn by SDL's software renderer so that
# the host holds no GL context.
pkg_check_modules(SDL2 REQUIRED IMPORTED_TARGET sdl2)

add_library(kdswap_warnings INTERFACE)
target_compile_options(kdswap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${KDSWAP_WERROR}>:-Werror>)
if(KDSWAP_SANITIZE)
    target_compile_options(kdswap_warnings INTERFACE -fsanitize=${KDSWAP_SANITIZE}
                           -fno-omit-frame-pointer)
    target_link_options(kdswap_warnings INTERFACE -fsanitize=${KDSWAP_SANITIZE})
    if(KDSWAP_SANITIZE MATCHES "undefined")
        # Undefined behaviour stops the run (a finding), rather than printing and going on.
        target_compile_options(kdswap_warnings INTERFACE -fno-sanitize-recover=undefined)
    endif()
    if(NOT KDSWAP_FUZZ)
        # -O1 and line tables only (-g1: every report still names file and line): UBSan's
        # checks at -O2 with full debug information made this build several times the Release
        # build's time for no check more (docs/PERFORMANCE.md#why-the-code-is-as-it-is); ASan's
        # own advice is -O1 or higher.
        target_compile_options(kdswap_warnings INTERFACE -O1 -g1)
    endif()
endif()

# Core library: volumes, readers, k-d tree, resampling, transfer functions, cameras, images.
# Knows nothing of MPI or OpenGL.
file(GLOB KDSWAP_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp src/io/*.cpp src/flow/*.cpp)
add_library(kdswap_core STATIC ${KDSWAP_CORE_SOURCES})
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(TIFF REQUIRED)
# HDF5 volumes (Debian's libhdf5-openmpi-dev, the parallel build; each rank reads its own
# hyperslab through it).
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
target_include_directories(kdswap_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kdswap_core PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE kdswap_warnings OpenEXR::OpenEXR
                      PNG::PNG ZLIB::ZLIB kdswap_nifti
                      PkgConfig::TURBOJPEG PkgConfig::LZ4 TIFF::TIFF PkgConfig::HDF5)

# Compositor: serial reference and binary swap, MPI behind a thin communicator seam. No GL.
file(GLOB KDSWAP_COMPOSITOR_SOURCES CONFIGURE_DEPENDS compositor/*.cpp)
add_library(kdswap_compositor STATIC ${KDSWAP_COMPOSITOR_SOURCES})
target_link_libraries(kdswap_compositor PUBLIC kdswap_core MPI::MPI_CXX PRIVATE kdswap_warnings
                      PkgConfig::LZ4)

# Session: the run's collectives between the host and the render ranks (the setup, the frame
# message, the gather, the watchdog, loading bricks), their order in one header
# (session/frame_protocol.h). No GL: the bricks a rank renders are an interface node/ fills.
file(GLOB KDSWAP_SESSION_SOURCES CONFIGURE_DEPENDS session/*.cpp)
add_library(kdswap_session STATIC ${KDSWAP_SESSION_SOURCES})
target_link_libraries(kdswap_session PUBLIC kdswap_core kdswap_compositor PRIVATE kdswap_warnings)

# Node: a render rank's whole role; every OpenGL/OSMesa type lives here. The GLSL sources in
# node/shaders/ are compiled into the library as strings (re-generated when one changes).
file(GLOB KDSWAP_SHADER_FILES CONFIGURE_DEPENDS node/shaders/*)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${KDSWAP_SHADER_FILES})
set(KDSWAP_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/node/shader_sources.cpp)
set(KDSWAP_SHADER_TEXT "// Generated by CMakeLists.txt from node/shaders/; do not edit.\n")
string(APPEND KDSWAP_SHADER_TEXT "#include \"node/shader_sources.h\"\n")
string(APPEND KDSWAP_SHADER_TEXT "namespace kdswap::node::shaders {\n")
foreach(shader ${KDSWAP_SHADER_FILES})
    get_filename_component(shader_name ${shader} NAME)
    string(MAKE_C_IDENTIFIER ${shader_name} shader_id)
    file(READ ${shader} shader_text)
    string(APPEND KDSWAP_SHADER_TEXT
           "extern const char* const ${shader_id} = R\"glsl(${shader_text})glsl\";\n")
endforeach()
string(APPEND KDSWAP_SHADER_TEXT "}  // namespace kdswap::node::shaders\n")
file(CONFIGURE OUTPUT ${KDSWAP_SHADER_CPP} CONTENT "${KDSWAP_SHADER_TEXT}" @ONLY)
file(GLOB KDSWAP_NODE_SOURCES CONFIGURE_DEPENDS node/*.cpp)
add_library(kdswap_node STATIC ${KDSWAP_NODE_SOURCES} ${KDSWAP_SHADER_CPP})
target_link_libraries(kdswap_node PUBLIC kdswap_core kdswap_compositor kdswap_session PRIVATE kdswap_warnings
                      PkgConfig::OSMESA)
target_compile_definitions(kdswap_node PRIVATE GL_GLEXT_PROTOTYPES)

# Host: command line, scene files, frame loop, output.
file(GLOB KDSWAP_HOST_SOURCES CONFIGURE_DEPENDS host/*.cpp)
list(FILTER KDSWAP_HOST_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
if(KDSWAP_FUZZ)
    # The fuzz targets link the host's parsers only; the viewer's server (Boost.Beast) is slow
    # to build under the sanitizers and none of them reaches it.
    list(FILTER KDSWAP_HOST_SOURCES EXCLUDE REGEX
         ".*/(web_server|viewer_source|window_source|app)\\.cpp$")
endif()
add_library(kdswap_host STATIC ${KDSWAP_HOST_SOURCES})
target_link_libraries(kdswap_host PUBLIC kdswap_core kdswap_compositor kdswap_session kdswap_node
                      Threads::Threads
                      PRIVATE kdswap_warnings nlohmann_json::nlohmann_json CLI11::CLI11
                      Boost::headers PkgConfig::SDL2)
target_compile_definitions(kdswap_host PRIVATE
                           KDSWAP_PRESET_DIR="${PROJECT_SOURCE_DIR}/presets"
                           KDSWAP_WEB_DIR="${PROJECT_SOURCE_DIR}/host/web")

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
    target_link_libraries(kdswap_host PUBLIC kdswap_icet)
    # Only the benchmark's source asks whether IceT is there: the define is its alone, so that
    # switching IceT on or off rebuilds that one file, not every file of the host and the tests.
    set_source_files_properties(host/bench_composite.cpp PROPERTIES
                                COMPILE_DEFINITIONS KDSWAP_WITH_ICET=1)
endif()

# The program (not in the fuzz build, whose host library has no viewer).
if(NOT KDSWAP_FUZZ)
    add_executable(kdswap host/main.cpp)
    target_link_libraries(kdswap PRIVATE kdswap_host kdswap_warnings)
endif()

include(CTest)
if(KDSWAP_FUZZ)
    add_subdirectory(tests/fuzz)
elseif(BUILD_TESTING)
    add_subdirectory(tests)
endif()
