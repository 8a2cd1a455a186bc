# Benchmark programs: they print numbers; they are not tests.
find_path(LIBNOISE_INCLUDE_DIR libnoise/noise.h)
find_library(LIBNOISE_LIBRARY noise)
if(LIBNOISE_INCLUDE_DIR AND LIBNOISE_LIBRARY)
  add_executable(texbake_bench_noise bench_noise.cpp)
  target_include_directories(texbake_bench_noise PRIVATE ${LIBNOISE_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(texbake_bench_noise PRIVATE texbake ${LIBNOISE_LIBRARY} texbake_warnings)
else()
  message(STATUS "libnoise-dev not found: texbake_bench_noise is not built (apt-get install libnoise-dev)")
endif()

add_executable(texbake_bench_image bench_image.cpp)
target_include_directories(texbake_bench_image PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(texbake_bench_image PRIVATE texbake OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util texbake_warnings)

add_executable(texbake_bench_bake bench_bake.cpp)
target_compile_definitions(texbake_bench_bake PRIVATE TEXBAKE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/data/examples")
target_link_libraries(texbake_bench_bake PRIVATE texbake texbake_warnings)

add_executable(texbake_bench_camera bench_camera.cpp)
target_include_directories(texbake_bench_camera PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(texbake_bench_camera PRIVATE texbake texbake_warnings)
