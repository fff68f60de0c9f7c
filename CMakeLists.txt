cmake_minimum_required(VERSION 3.22)
project(Weft VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Geometry-aware garment re-texturing")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(WEFT_BUILD_TESTS "Build the GoogleTest and QtTest suites" ON)
option(WEFT_BUILD_GUI "Build the Qt user interface (weft_ui and weft)" ON)
option(WEFT_BUILD_BENCH "Build the benchmark programs in bench/" ON)
option(WEFT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# A CUDA-enabled LibTorch is picked up through CMAKE_PREFIX_PATH; nothing here assumes the CPU:
# the device is chosen at run time from the settings.

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(WEFT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio video photo)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenColorIO's own CMake config on Debian 12 points at /include; pkg-config is correct.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)

# Warnings for our own code only (third-party headers come in as SYSTEM).
set(WEFT_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

add_subdirectory(core)
if(WEFT_BUILD_GUI)
  find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGLWidgets Charts Concurrent Test)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
if(WEFT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
install(DIRECTORY resources/clips DESTINATION ${CMAKE_INSTALL_DATADIR}/weft)

if(WEFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
