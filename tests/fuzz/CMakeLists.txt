add_executable(texbake_fuzz_graph fuzz_graph.cpp)
target_compile_options(texbake_fuzz_graph PRIVATE -fsanitize=fuzzer)
target_link_options(texbake_fuzz_graph PRIVATE -fsanitize=fuzzer)
target_compile_definitions(texbake_fuzz_graph PRIVATE TEXBAKE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/data/examples")
target_link_libraries(texbake_fuzz_graph PRIVATE texbake)

# Image files (PNG, JPEG, TIFF, EXR, HDR) through the image node's reading,
# pyramid and lookups; it uses the library's internal image headers.
add_executable(texbake_fuzz_image fuzz_image.cpp)
target_compile_options(texbake_fuzz_image PRIVATE -fsanitize=fuzzer)
target_link_options(texbake_fuzz_image PRIVATE -fsanitize=fuzzer)
target_include_directories(texbake_fuzz_image PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(texbake_fuzz_image PRIVATE texbake)

# pbrt scene text through import-pbrt's reader, compile and a tiny bake.
add_executable(texbake_fuzz_pbrt fuzz_pbrt.cpp)
target_compile_options(texbake_fuzz_pbrt PRIVATE -fsanitize=fuzzer)
target_link_options(texbake_fuzz_pbrt PRIVATE -fsanitize=fuzzer)
target_compile_definitions(texbake_fuzz_pbrt PRIVATE TEXBAKE_PBRT_DIR="${PROJECT_SOURCE_DIR}/data/pbrt")
target_link_libraries(texbake_fuzz_pbrt PRIVATE texbake)
