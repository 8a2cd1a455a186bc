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
  test_formats.cpp
  test_engine.cpp
  test_normalmap.cpp
  test_outputs.cpp
  test_tiling.cpp
  test_pbrt.cpp
  in_process.cpp
)
target_include_directories(texbake_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(texbake_tests PRIVATE texbake texbake_cli doctest::doctest OpenImageIO::OpenImageIO texbake_warnings)
target_compile_definitions(texbake_tests PRIVATE
  TEXBAKE_EXE="$<TARGET_FILE:texbake_app>"
  TEXBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(texbake_tests texbake_app)
doctest_discover_tests(texbake_tests)
# doctest_discover_tests cuts a case's name at ";" (a CMake list separator),
# and ctest then runs --test-case=<the cut name>, which matches no case and
# passes without running anything. No name may hold one.
add_test(NAME "every doctest case's name reaches ctest whole (no semicolon)"
         COMMAND bash -c "! grep -n 'TEST_CASE(\"[^\"]*;' ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")

# Golden-image regression: one CTest entry per example graph.
file(GLOB TEXBAKE_EXAMPLES ${PROJECT_SOURCE_DIR}/data/examples/*.json)
foreach(graph ${TEXBAKE_EXAMPLES})
  get_filename_component(name ${graph} NAME_WE)
  add_test(NAME "golden image: ${name}"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/check.sh $<TARGET_FILE:texbake_app> ${graph}
                   ${CMAKE_CURRENT_SOURCE_DIR}/golden ${CMAKE_CURRENT_BINARY_DIR}/golden_out)
endforeach()

# The documentation as a user meets it: every shell block of README.md and
# docs/*.md runs (one CTest entry per page), the node tables are the
# registry's, and nothing points outside the repository.
file(GLOB TEXBAKE_DOC_PAGES ${PROJECT_SOURCE_DIR}/docs/*.md)
foreach(page ${PROJECT_SOURCE_DIR}/README.md ${TEXBAKE_DOC_PAGES})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${page})
  add_test(NAME "docs: every shell block of ${rel} runs"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_blocks.sh $<TARGET_FILE:texbake_app> ${PROJECT_SOURCE_DIR} ${page}
                   ${PROJECT_SOURCE_DIR}/README.md ${TEXBAKE_DOC_PAGES})
endforeach()
add_test(NAME "docs: format.md's node tables are the registry's"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_node_tables.sh $<TARGET_FILE:texbake_app>
                 ${PROJECT_SOURCE_DIR}/docs/format.md)
add_test(NAME "docs: no file refers outside the repository"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/self_contained.sh ${PROJECT_SOURCE_DIR})

set(TEXBAKE_CONSUMER_FLAGS "")
if(TEXBAKE_SANITIZE OR TEXBAKE_FUZZ)
  set(TEXBAKE_CONSUMER_FLAGS "-fsanitize=address,undefined")
endif()
if(TEXBAKE_FUZZ)
  string(APPEND TEXBAKE_CONSUMER_FLAGS " -fsanitize=fuzzer-no-link")
endif()
# texbake as a library: an outside CMake project finds the installed package
# (in a temporary prefix) and bakes a graph through the public API.
add_test(NAME "library: a consumer project builds against the installed package and bakes"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CXX_COMPILER} "${TEXBAKE_CONSUMER_FLAGS}")
