cmake_minimum_required(VERSION 3.20)
project(texbake VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# No FMA contraction anywhere (clang's default is on, GCC's fast: FMA is in
# aarch64's baseline and in the AVX2 and AVX-512 builds): a*b+c rounds twice
# on every architecture and instruction set, so all compute the same bits.
add_compile_options(-ffp-contract=off)

option(TEXBAKE_BUILD_TESTS "Build the test suite" ON)
option(TEXBAKE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TEXBAKE_FUZZ "Build the libFuzzer target (clang only; implies the sanitizers)" OFF)
if(TEXBAKE_SANITIZE OR TEXBAKE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TEXBAKE_FUZZ)
  # Coverage instrumentation for the whole library, so the fuzzer sees into it.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
find_package(Threads REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
include(cmake/texbakeOpenImageIOFix.cmake)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# cpp-httplib (Debian's libcpp-httplib-dev, a compiled library with its
# header), for texbake serve.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(texbake_warnings INTERFACE)
# -Wextra includes -Wmissing-field-initializers: a parameter or node type
# is built by its constructor and chainable setters (texbake/registry.h),
# not by a brace list that leaves members out.
target_compile_options(texbake_warnings INTERFACE -Wall -Wextra)

include(cmake/texbakeIsa.cmake)
# The per-ISA loop families: each .inc built once per instruction set and
# chosen at run time (src/core/isa.h), so one binary runs on any x86-64 and
# uses AVX2/AVX-512 where present. The loops that take square roots build
# without errno, so sqrt is the vector instruction (the same correctly
# rounded result). A new family is one call here (cmake/texbakeIsa.cmake).
texbake_isa_family(NAME camera INC geometry/camera.inc HEADER geometry/camera.h
                   TABLE CameraKernels kCameraKernels LOOKUP cameraKernels NO_MATH_ERRNO)
texbake_isa_family(NAME noise INC noise/kernels.inc HEADER noise/kernels.h
                   TABLE NoiseKernels kNoiseKernels LOOKUP noiseKernels BUILDS base avx2 avx512vbmi)
texbake_isa_family(NAME subsample INC textures/subsample.inc HEADER textures/subsample.h
                   TABLE SubsampleKernels kSubsampleKernels LOOKUP subsampleKernels)
texbake_isa_family(NAME cells INC textures/cells.inc HEADER textures/cells.h
                   TABLE CellKernels kCellKernels LOOKUP cellKernels NO_MATH_ERRNO)
texbake_isa_family(NAME encode INC bake/encode.inc HEADER bake/encode.h
                   TABLE EncodeKernels kEncodeKernels LOOKUP encodeKernels)
texbake_isa_family(NAME mapping INC mappings/mapping_kernels.inc HEADER mappings/mapping_kernels.h
                   TABLE MappingKernels kMappingKernels LOOKUP mappingKernels NO_MATH_ERRNO)
texbake_isa_family(NAME ewa INC image/ewa_avx512.inc HEADER image/ewa.h
                   TABLE EwaKernels kEwaKernels LOOKUP ewaKernels BUILDS avx512)

add_library(texbake_core_objects OBJECT
  ${TEXBAKE_ISA_SOURCES}
  src/core/isa.cpp
  src/core/platform.cpp
  src/core/version.cpp
  src/core/error.cpp
  src/core/program.cpp
  src/core/vecmath.cpp
  src/core/atomic_files.cpp
  src/core/limits.cpp
  src/core/text_formats.cpp
  src/graph/registry.cpp
  src/graph/params.cpp
  src/graph/compiler.cpp
  src/graph/graph.cpp
  src/graph/outputs.cpp
  src/geometry/scene.cpp
  src/geometry/camera.cpp
  src/mappings/mappings.cpp
  src/noise/perlin.cpp
  src/noise/fbm.cpp
  src/image/ewa.cpp
  src/textures/basic.cpp
  src/textures/pattern.cpp
  src/textures/checkerboard.cpp
  src/textures/dots.cpp
  src/textures/noise_textures.cpp
  src/textures/stripes_rings_wood.cpp
  src/textures/shared_params.cpp
  src/textures/remap_ramp.cpp
  src/textures/normalmap.cpp
  src/textures/antialias.cpp
  src/textures/image_texture.cpp
  src/image/mipmap.cpp
  src/image/image_cache.cpp
  src/textures/builtin.cpp
  src/bake/bake.cpp
  src/bake/store.cpp
  src/bake/write_images.cpp
  src/bake/probe.cpp
  src/evaluation/compare.cpp
  src/io/formats.cpp
  src/io/read.cpp
  src/io/write.cpp
  src/io/png.cpp
  src/io/exr.cpp
  src/io/sha1.cpp
  src/io/contact_sheet.cpp
  src/evaluation/speed_error.cpp
  src/pbrt/classes.cpp
  src/pbrt/convert.cpp
  src/pbrt/import.cpp
  src/pbrt/lexer.cpp
  src/pbrt/matrix.cpp
  src/pbrt/reader.cpp
  src/pbrt/scene.cpp
)
# Position-independent, so that the Python module (a shared object) can link
# the library; the program's code is the same bits (tested byte for byte).
set_target_properties(texbake_core_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Surface::at (scene.cpp) shares the camera loops' sin, cos and atan2
# (src/core/trig.h), so it builds without errno like them; EWA's axes for a
# batch (mipmap.cpp) likewise (a loop of square roots).
set_source_files_properties(src/geometry/scene.cpp src/image/mipmap.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
set_source_files_properties(src/core/version.cpp PROPERTIES COMPILE_DEFINITIONS TEXBAKE_VERSION="${PROJECT_VERSION}")
target_include_directories(texbake_core_objects PRIVATE include src)
target_link_libraries(texbake_core_objects PRIVATE nlohmann_json::nlohmann_json PNG::PNG OpenEXR::OpenEXR Imath::Imath texbake_warnings)

# OpenImageIO, for the formats texbake does not read and write itself
# (src/io/image_library.h): linked into texbake::texbake, the library other
# programs use; loaded on first use by the texbake program, as the module
# texbake-openimageio.so, so that a command needing no such file does not
# pay the ~0.4 s Debian's OpenImageIO takes to load.
add_library(texbake_openimageio OBJECT src/io/oiio_read.cpp src/io/oiio_write.cpp src/io/oiio_sheet.cpp)
set_target_properties(texbake_openimageio PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(texbake_openimageio PRIVATE src include)
target_link_libraries(texbake_openimageio PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json texbake_warnings)

# The library with OpenImageIO linked in (texbake::texbake, installed), and
# the same without it (texbake_core, for the program).
add_library(texbake STATIC src/io/oiio_linked.cpp $<TARGET_OBJECTS:texbake_core_objects>
                           $<TARGET_OBJECTS:texbake_openimageio>)
add_library(texbake::texbake ALIAS texbake)
add_library(texbake_core STATIC $<TARGET_OBJECTS:texbake_core_objects>)
foreach(lib texbake texbake_core)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE src)
  target_link_libraries(${lib} PUBLIC nlohmann_json::nlohmann_json Threads::Threads PRIVATE PNG::PNG OpenEXR::OpenEXR
                        Imath::Imath texbake_warnings)
endforeach()
target_link_libraries(texbake PRIVATE OpenImageIO::OpenImageIO)

add_library(texbake-openimageio MODULE src/io/oiio_module.cpp $<TARGET_OBJECTS:texbake_openimageio>)
set_target_properties(texbake-openimageio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(texbake-openimageio PRIVATE src include)
target_link_libraries(texbake-openimageio PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json texbake_warnings)

add_library(texbake_cli STATIC
  src/cli/main.cpp
  src/cli/common.cpp
  src/cli/render.cpp
  src/cli/render_report.cpp
  src/cli/variants.cpp
  src/cli/probe.cpp
  src/cli/validate.cpp
  src/cli/nodes.cpp
  src/cli/diff.cpp
  src/cli/info.cpp
  src/cli/stitch.cpp
  src/cli/schema.cpp
  src/cli/sheet.cpp
  src/cli/bench.cpp
  src/cli/import_pbrt.cpp
  src/cli/serve.cpp
)
# The page of `texbake serve`, embedded (src/serve/assets.h).
set(TEXBAKE_PAGE_FILES index.html app.js style.css)
list(TRANSFORM TEXBAKE_PAGE_FILES PREPEND ${PROJECT_SOURCE_DIR}/src/serve/page/ OUTPUT_VARIABLE TEXBAKE_PAGE_PATHS)
string(REPLACE ";" "," TEXBAKE_PAGE_LIST "${TEXBAKE_PAGE_FILES}")
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/serve_assets.cpp
                   COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/src/serve/page -DFILES=${TEXBAKE_PAGE_LIST}
                           -DOUT=${PROJECT_BINARY_DIR}/serve_assets.cpp -P ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
                   DEPENDS ${TEXBAKE_PAGE_PATHS} ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
                   COMMENT "embedding the serve page")
set_target_properties(texbake_cli texbake texbake_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(texbake_cli PUBLIC src)
# The subcommands; a program links them with texbake (the tests) or
# texbake_core (the texbake program).
target_include_directories(texbake_cli PUBLIC include)
target_link_libraries(texbake_cli PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE texbake_warnings)
# The built-in bench suite; TEXBAKE_BENCH_DIR overrides it at run time.
target_compile_definitions(texbake_cli PRIVATE TEXBAKE_BENCH_DIR="${PROJECT_SOURCE_DIR}/data/bench")

file(RELATIVE_PATH TEXBAKE_MODULE_RELDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/texbake)
# Where the program finds its modules (for the program and the tests).
add_library(texbake_module_loader OBJECT src/core/module_loader.cpp)
target_include_directories(texbake_module_loader PRIVATE src include)
target_compile_definitions(texbake_module_loader PRIVATE TEXBAKE_MODULE_RELDIR="${TEXBAKE_MODULE_RELDIR}")
target_link_libraries(texbake_module_loader PRIVATE texbake_warnings)
add_executable(texbake_app apps/texbake.cpp src/io/oiio_loaded.cpp $<TARGET_OBJECTS:texbake_module_loader>)
# The module resolves texbake's own functions (Error, the formats table)
# from the program: every one exported, and the whole core linked in.
set_target_properties(texbake_app PROPERTIES OUTPUT_NAME texbake ENABLE_EXPORTS ON)
target_include_directories(texbake_app PRIVATE src)

target_link_libraries(texbake_app PRIVATE texbake_cli texbake_core ${CMAKE_DL_LIBS} texbake_warnings)
target_link_options(texbake_app PRIVATE "LINKER:--whole-archive" "$<TARGET_FILE:texbake_core>" "LINKER:--no-whole-archive")
add_dependencies(texbake_app texbake-openimageio texbake-serve)

# texbake serve as the module texbake-serve.so, loaded for that command only:
# cpp-httplib brings OpenSSL, zlib and brotli, ~4 ms more on every start-up
# (measured: texbake --version 6.7 → 10.7 ms) if the program linked them.
add_library(texbake-serve MODULE src/serve/serve_module.cpp src/serve/serve.cpp src/serve/session.cpp ${PROJECT_BINARY_DIR}/serve_assets.cpp)
set_target_properties(texbake-serve PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(texbake-serve PRIVATE src include)
target_link_libraries(texbake-serve PRIVATE PkgConfig::HTTPLIB CLI11::CLI11 nlohmann_json::nlohmann_json texbake_warnings)

# The Python module (docs/python.md): on by default where Python 3 with its
# headers and pybind11 are found; build/python is importable as it is built.
option(TEXBAKE_PYTHON "Build the Python module (pybind11)" ON)
if(TEXBAKE_SANITIZE OR TEXBAKE_FUZZ)
  # An instrumented module would need the sanitizer runtime preloaded into Python.
  set(TEXBAKE_PYTHON OFF)
endif()
if(TEXBAKE_PYTHON)
  # Debian's interpreter, the one python3-numpy is for, unless told another.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(Python_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "texbake: the Python module is not built (Python 3 headers or pybind11 missing: scripts/install-deps.sh installs them)")
    set(TEXBAKE_PYTHON OFF)
  endif()
endif()

if(TEXBAKE_BUILD_TESTS)
  enable_testing()
  find_package(doctest CONFIG REQUIRED)
  include(doctest)
  add_subdirectory(tests)
endif()

if(TEXBAKE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

option(TEXBAKE_BUILD_BENCH "Build the benchmark programs" ON)
if(TEXBAKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# `cmake --install build` (prefix /usr/local by default) puts texbake on PATH
# and its bench suite where `texbake bench` looks first (PREFIX/share/texbake/bench),
# and installs the library as a CMake package: find_package(texbake) then
# target_link_libraries(app texbake::texbake).
install(TARGETS texbake_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS texbake-openimageio texbake-serve LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/texbake)
install(DIRECTORY data/bench/ DESTINATION ${CMAKE_INSTALL_DATADIR}/texbake/bench FILES_MATCHING PATTERN "*.json")
# The bench's image scene reads ../images/checker.png.
install(FILES data/images/checker.png DESTINATION ${CMAKE_INSTALL_DATADIR}/texbake/images)

install(TARGETS texbake texbake_warnings EXPORT texbakeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/texbake DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT texbakeTargets NAMESPACE texbake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texbake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/texbakeConfig.cmake.in ${PROJECT_BINARY_DIR}/texbakeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texbake)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/texbakeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/texbakeConfig.cmake ${PROJECT_BINARY_DIR}/texbakeConfigVersion.cmake
              cmake/texbakeOpenImageIOFix.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texbake)
