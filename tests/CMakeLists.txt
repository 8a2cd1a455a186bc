# The tests mirror src: tests/MODULE/test_*.cpp for src/MODULE (core,
# graph, textures, noise, mappings, geometry, image, io, bake, evaluation,
# cli, pbrt), a file per family of what they check.
file(GLOB TEXBAKE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
list(SORT TEXBAKE_TEST_SOURCES)
add_executable(texbake_tests
  $<TARGET_OBJECTS:texbake_module_loader>
  main.cpp
  ${TEXBAKE_TEST_SOURCES}
  in_process.cpp
)
target_include_directories(texbake_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(texbake_tests PRIVATE texbake_cli texbake doctest::doctest OpenImageIO::OpenImageIO PNG::PNG texbake_warnings)
target_compile_definitions(texbake_tests PRIVATE
  TEXBAKE_EXE="$<TARGET_FILE:texbake_app>"
  TEXBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(texbake_tests texbake_app)
# The doctest cases as CTest entries: whole files grouped in file order into
# entries of up to TEXBAKE_TEST_SHARD cases (doctest's --source-file takes a
# comma-separated list), a larger file in runs of that many (with --first/
# --last, which count the cases passing the filter, in line order). Each
# start of the test program costs ~0.4 s with Debian's OpenImageIO (the
# loader binds ~260 shared libraries): one entry per case would be 60 s of
# the suite, one per file 8 s, these groups 3 s. A single case:
# texbake_tests -tc="NAME"; a file: texbake_tests -sf="*test_x.cpp". A
# group holds one module's files (entries are named by module).
set(TEXBAKE_TEST_SHARD 30)
set(group_module "")
set(group_files "")
set(group_filter "")
set(group_count 0)
function(texbake_add_group)
  if(group_count GREATER 0)
    string(REPLACE ";" ", " names "${group_files}")
    add_test(NAME "doctest ${group_module}: ${names} (${group_count} cases)"
             COMMAND texbake_tests --source-file=${group_filter} --no-version)
  endif()
endfunction()
foreach(src ${TEXBAKE_TEST_SOURCES})
  get_filename_component(file ${src} NAME)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  file(STRINGS ${src} cases REGEX "^TEST_CASE\\(")
  list(LENGTH cases count)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
  math(EXPR total "${group_count} + ${count}")
  if(total GREATER TEXBAKE_TEST_SHARD OR NOT module STREQUAL group_module)
    texbake_add_group()
    set(group_module ${module})
    set(group_files "")
    set(group_filter "")
    set(group_count 0)
  endif()
  if(count GREATER TEXBAKE_TEST_SHARD)
    set(first 1)
    while(first LESS_EQUAL count)
      math(EXPR last "${first} + ${TEXBAKE_TEST_SHARD} - 1")
      if(last GREATER count)
        set(last ${count})
      endif()
      add_test(NAME "doctest ${module}: ${file} (cases ${first}-${last} of ${count})"
               COMMAND texbake_tests --source-file=*/${file} --first=${first} --last=${last} --no-version)
      math(EXPR first "${last} + 1")
    endwhile()
  else()
    list(APPEND group_files ${file})
    if(group_filter STREQUAL "")
      set(group_filter "*/${file}")
    else()
      set(group_filter "${group_filter},*/${file}")
    endif()
    math(EXPR group_count "${group_count} + ${count}")
  endif()
endforeach()
texbake_add_group()
# Every case is in some entry: the entries' ranges cover the count of each
# file, and that count is what doctest itself sees (a case defined in a way
# the line match above misses would be left out).
add_test(NAME "every doctest case is in a CTest entry"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_shards.sh $<TARGET_FILE:texbake_tests> ${CMAKE_CURRENT_SOURCE_DIR})

# No per-ISA loop object defines a weak function that baseline callers
# could be linked to (check_isa_objects.sh says why). Optimised builds only:
# at -O0, and with the sanitizers' instrumentation, even std::vector's
# accessors stay out of line there (such builds are for this machine's own
# checks, not for other CPUs).
# x86-64 only: aarch64 has one build of each family.
if(TEXBAKE_ARCH STREQUAL "x86_64" AND NOT TEXBAKE_SANITIZE AND NOT TEXBAKE_FUZZ AND
   CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  add_test(NAME "library: the per-ISA loops define no weak functions"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_isa_objects.sh "$<TARGET_OBJECTS:texbake_core_objects>")
endif()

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
# orders by the last run's times, which a fresh clone has not got, and which
# it cannot read back for names with spaces: CTestCostData.txt splits at the
# first one, so every entry here costs 0 there).
set_tests_properties("docs: every shell block of README.md runs" "docs: every shell block of docs/workflows.md runs"
                     PROPERTIES COST 1000)
if(TEXBAKE_PYTHON)
  foreach(page ${PROJECT_SOURCE_DIR}/README.md ${TEXBAKE_DOC_PAGES})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${page})
    set_property(TEST "docs: every shell block of ${rel} runs" APPEND PROPERTY ENVIRONMENT "TEXBAKE_PYTHON=${Python_EXECUTABLE}")
  endforeach()
endif()
add_test(NAME "docs: format.md's node tables are the registry's"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_node_tables.sh $<TARGET_FILE:texbake_app>
                 ${PROJECT_SOURCE_DIR}/docs/format.md)
# The image library is behind src/io (read.h, write.h, contact_sheet.h):
# nothing else in the library or the command line includes it. And the
# layers run one way: src/core includes only core and the image vocabulary
# (texbake/image.h, error.h, version.h, vecmath.h, limits.h), src/io only io and those.
add_test(NAME "library: only src/io includes OpenImageIO; core and io include no layer above them"
         COMMAND bash -c "! grep -rlnE '#include <OpenImageIO/' src include | grep -v '^src/io/' && ! grep -rnE '#include \"' src/core | grep -vE '#include \"(core/|texbake/(image|error|version|vecmath|limits)[.]h)' && ! grep -rnE '#include \"' src/io | grep -vE '#include \"(core/|io/|texbake/(image|error|version|vecmath|limits)[.]h)'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# The library names run options with option() (texbake/error.h) and the CLI
# spells them as flags: no string below src/cli and src/serve names one of
# texbake's flags (19 did before; checked to fail with one put back).
add_test(NAME "library: no message below the CLI names a command-line flag"
         COMMAND bash -c "! grep -rnE '\"[^\"]*(--(region|dtype|encoding|node|limit|material|all|set|res|outdir|format|tile|threads|spp)\\b|[ \"]-o[ \"])' src --include=*.cpp --include=*.h --include=*.inc | grep -vE '^src/(cli|serve)/' | grep -vE '^[^:]*:[0-9]+:\\s*//'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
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
# A cross build's consumer is built with the same toolchain (and arm64 root).
add_test(NAME "library: a consumer project builds against the installed package and bakes"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CXX_COMPILER} "${TEXBAKE_CONSUMER_FLAGS}" "${CMAKE_TOOLCHAIN_FILE}" "${TEXBAKE_ARM64_ROOT}")
# The third longest (~8 s: a CMake configure and build): declared last, it
# would otherwise start last and finish alone (suite 30.4 s; started third,
# 27 s).
set_tests_properties("library: a consumer project builds against the installed package and bakes" PROPERTIES COST 900)

# The Python module (python/): its unittest suite against the program's own
# files, probe, nodes and diff, with Debian's python3 and numpy.
if(TEXBAKE_PYTHON)
  add_test(NAME "python: test_texbake.py" COMMAND ${Python_EXECUTABLE} -m unittest -v test_texbake
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties("python: test_texbake.py" PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TEXBAKE_EXE=$<TARGET_FILE:texbake_app>")
endif()

# texbake serve: its HTTP API and refusals (Python's http.client), and its
# page in headless Chromium (Debian's chromium, chromium-driver,
# python3-selenium), each against a server the test starts on port 0.
if(TEXBAKE_PYTHON)
  add_test(NAME "serve: test_http.py" COMMAND ${Python_EXECUTABLE} -m unittest -v test_http
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/serve)
  add_test(NAME "serve: test_page.py (headless Chromium)" COMMAND ${Python_EXECUTABLE} -m unittest -v test_page
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/serve)
  set_tests_properties("serve: test_http.py" "serve: test_page.py (headless Chromium)" PROPERTIES
                       ENVIRONMENT "TEXBAKE_EXE=$<TARGET_FILE:texbake_app>" RESOURCE_LOCK serve)
endif()
