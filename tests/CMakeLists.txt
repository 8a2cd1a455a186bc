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
  test_golden.cpp
  test_antialias.cpp
  in_process.cpp
)
target_include_directories(texbake_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(texbake_tests PRIVATE texbake texbake_cli doctest::doctest OpenImageIO::OpenImageIO texbake_warnings)
target_compile_definitions(texbake_tests PRIVATE
  TEXBAKE_EXE="$<TARGET_FILE:texbake_app>"
  TEXBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(texbake_tests texbake_app)
# The doctest cases as CTest entries: one entry per run of up to
# TEXBAKE_TEST_SHARD cases of one file (doctest's --source-file with
# --first/--last, which count the cases passing the filter, in line order).
# One entry per case would start the test program 130 times, and each start
# costs ~0.4 s with Debian's OpenImageIO (the loader binds ~260 shared
# libraries): 50 s of the suite. A single case: texbake_tests -tc="NAME".
set(TEXBAKE_TEST_SHARD 12)
file(GLOB TEXBAKE_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${TEXBAKE_TEST_SOURCES})
  get_filename_component(file ${src} NAME)
  file(STRINGS ${src} cases REGEX "^TEST_CASE\\(")
  list(LENGTH cases count)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
  set(first 1)
  while(first LESS_EQUAL count)
    math(EXPR last "${first} + ${TEXBAKE_TEST_SHARD} - 1")
    if(last GREATER count)
      set(last ${count})
    endif()
    add_test(NAME "${file}: cases ${first}-${last} of ${count}"
             COMMAND texbake_tests --source-file=*/${file} --first=${first} --last=${last} --no-version)
    math(EXPR first "${last} + 1")
  endwhile()
endforeach()
# Every case is in some entry: the entries' ranges cover the count of each
# file, and that count is what doctest itself sees (a case defined in a way
# the line match above misses would be left out).
add_test(NAME "every doctest case is in a CTest entry"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_shards.sh $<TARGET_FILE:texbake_tests> ${CMAKE_CURRENT_SOURCE_DIR})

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
# The two longest entries start first even in a fresh build tree (ctest
# orders by the last run's times, which a fresh clone has not got).
set_tests_properties("docs: every shell block of README.md runs" "docs: every shell block of docs/workflows.md runs"
                     PROPERTIES COST 1000)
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
