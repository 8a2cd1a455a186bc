add_executable(texbake_tests
  main.cpp
  test_graph.cpp
  test_mappings.cpp
  test_checkerboard.cpp
  test_cli.cpp
  test_noise.cpp
  test_isa.cpp
  test_image.cpp
  test_workflows.cpp
  test_bench.cpp
  test_stability.cpp
)
target_include_directories(texbake_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(texbake_tests PRIVATE texbake doctest::doctest OpenImageIO::OpenImageIO texbake_warnings)
target_compile_definitions(texbake_tests PRIVATE
  TEXBAKE_EXE="$<TARGET_FILE:texbake_app>"
  TEXBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(texbake_tests texbake_app)
doctest_discover_tests(texbake_tests)

# Golden-image regression: one CTest entry per example graph.
file(GLOB TEXBAKE_EXAMPLES ${PROJECT_SOURCE_DIR}/data/examples/*.json)
foreach(graph ${TEXBAKE_EXAMPLES})
  get_filename_component(name ${graph} NAME_WE)
  add_test(NAME "golden image: ${name}"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/check.sh $<TARGET_FILE:texbake_app> ${graph}
                   ${CMAKE_CURRENT_SOURCE_DIR}/golden ${CMAKE_CURRENT_BINARY_DIR}/golden_out)
endforeach()
