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
# With debug information, at -O3 rather than CMake's -O2: without -ffast-math the results are the
# same to the bit (the fits' maps and the renders compared), and the per-pixel loops run faster
# (a 1080p re-texture 7%, the local/global fit 6%: docs/retexture.md).
string(REPLACE "-O2" "-O3" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")

option(WEFT_BUILD_TESTS "Build the GoogleTest and QtTest suites" ON)
option(WEFT_BUILD_GUI "Build the Qt user interface (weft_ui and weft)" ON)
option(WEFT_BUILD_BENCH "Build the benchmark programs in bench/" ON)
option(WEFT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WEFT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies WEFT_SANITIZE)" OFF)
# A CUDA-enabled LibTorch is picked up through CMAKE_PREFIX_PATH; nothing here assumes the CPU:
# the device is chosen at run time from the settings.

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(WEFT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WEFT_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(WEFT_SANITIZE ON)
  # Coverage for the fuzzer in all of Weft's code; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(WEFT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio video photo dnn)
find_package(OpenSSL REQUIRED)  # SHA-256 of model files
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # the local/global solver's sparse Cholesky
find_package(OpenMP REQUIRED)  # at::parallel_for runs in parallel only in code built with it
find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)  # its core library decodes Weft's own EXR files
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenColorIO's own CMake config on Debian 12 points at /include; pkg-config is correct.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
# Inflates the ZIP data of those EXR files, several times faster than zlib.
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)

# Warnings for our own code only (third-party headers come in as SYSTEM).
set(WEFT_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

add_subdirectory(core)
if(WEFT_BUILD_GUI)
  find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets Charts Concurrent Test)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
if(WEFT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# The install: binaries (app/), the bundled clip, the texture shelf, the preview's shaders, and the
# desktop integration (packaging/).
install(DIRECTORY resources/clips resources/textures DESTINATION ${CMAKE_INSTALL_DATADIR}/weft)
install(DIRECTORY shaders DESTINATION ${CMAKE_INSTALL_DATADIR}/weft)
if(WEFT_BUILD_GUI)
  install(FILES packaging/io.github.weft.Weft.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES packaging/io.github.weft.Weft.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
  install(FILES packaging/io.github.weft.Weft.mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
          RENAME io.github.weft.Weft.xml)
  install(FILES packaging/icons/io.github.weft.Weft.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
endif()

# cpack -G DEB: a .deb whose dependencies are Debian 12's runtime packages of what Weft links.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME weft)
set(CPACK_PACKAGE_CONTACT "The Weft developers <weft@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libtorch1.13, libopenblas0-pthread, libopencv-core406, libopencv-imgproc406, libopencv-imgcodecs406, \
libopencv-videoio406, libopencv-video406, libopencv-photo406, libopencv-dnn406, libssl3, libgomp1, libopenimageio2.4, libopenexr-3-1-30, libdeflate0, libopencolorio2.1, ffmpeg, \
libqt6widgets6, libqt6openglwidgets6, libqt6charts6, libqt6concurrent6, libqt6gui6, libqt6core6")
include(CPack)

if(WEFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
