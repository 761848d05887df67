# cooptraj_add_fuzzer(<name> SOURCES <.cpp files> [INCLUDES <dirs>] [LIBS <-l flags>] [SEEDS <dirs or files>]
#                     [SECONDS n] [MAX_LEN bytes] [DEPENDS <targets or files>] [FLAGS <compiler flags>])
# Builds a libFuzzer harness with clang (-fsanitize=fuzzer,address,undefined),
# independently of the main GCC build, by compiling the listed sources
# directly (so the code under test is instrumented), into build/bin/<name>.
# Registers a ctest `fuzz.<name>` (label fuzz) that runs it for SECONDS
# (default 10) on a scratch corpus in build/fuzz/<name>, seeded from SEEDS
# (folders, or files: those are linked into build/fuzz_seed_files/<name>).
# MAX_LEN caps the input size (libFuzzer's -max_len; default: its own, from
# the corpus) so that large real captures given as seeds do not slow a run;
# `./run fuzz` (tools/fuzz/run-fuzz.sh) reads the same settings from ctest.
# DEPENDS: what must be built first (e.g. generated sources). FLAGS come after
# the defaults (e.g. -std=c++17 for code whose headers need it).
# Without clang++ the fuzzer is skipped with a configure message; in a
# COOPTRAJ_SANITIZE build folder it is skipped silently.
find_program(COOPTRAJ_CLANGXX NAMES clang++ clang++-14)

function(cooptraj_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SECONDS;MAX_LEN" "SOURCES;INCLUDES;LIBS;SEEDS;DEPENDS;FLAGS" ${ARGN})
  if(NOT COOPTRAJ_CLANGXX)
    message(STATUS "clang++ not found: fuzzer ${name} is not built")
    return()
  endif()
  if(COOPTRAJ_SANITIZE)
    # A sanitizer build folder runs the unit and integration labels only.
    return()
  endif()
  if(NOT ARG_SECONDS)
    set(ARG_SECONDS 10)
  endif()
  if(NOT ARG_MAX_LEN)
    set(ARG_MAX_LEN 0)
  endif()
  set(out ${CMAKE_BINARY_DIR}/bin/${name})
  set(flags -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${PROJECT_SOURCE_DIR}/common/core/include)
  foreach(dir ${ARG_INCLUDES})
    list(APPEND flags -I${dir})
  endforeach()
  list(APPEND flags ${ARG_FLAGS})
  set(sources)
  foreach(src ${ARG_SOURCES})
    get_filename_component(abs ${src} ABSOLUTE)
    list(APPEND sources ${abs})
  endforeach()
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${COOPTRAJ_CLANGXX} ${flags} ${sources} ${ARG_LIBS} -o ${out}
    DEPENDS ${sources} ${ARG_DEPENDS}
    COMMENT "clang++ libFuzzer ${name}"
    VERBATIM)
  add_custom_target(${name} ALL DEPENDS ${out})
  set(corpus ${CMAKE_BINARY_DIR}/fuzz/${name})
  # Seed folders are passed as they are; seed files (libFuzzer takes folders
  # only) are linked into one folder of their own.
  set(seeds)
  set(seed_files ${CMAKE_BINARY_DIR}/fuzz_seed_files/${name})
  file(REMOVE_RECURSE ${seed_files})
  foreach(seed ${ARG_SEEDS})
    if(IS_DIRECTORY ${seed})
      list(APPEND seeds ${seed})
    elseif(EXISTS ${seed})
      get_filename_component(seed_name ${seed} NAME)
      file(MAKE_DIRECTORY ${seed_files})
      file(CREATE_LINK ${seed} ${seed_files}/${seed_name} SYMBOLIC)
    endif()
  endforeach()
  if(EXISTS ${seed_files})
    list(APPEND seeds ${seed_files})
  endif()
  add_test(NAME fuzz.${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
      ${CMAKE_COMMAND} -DFUZZER=${out} -DCORPUS=${corpus} -DSECONDS=${ARG_SECONDS} -DMAX_LEN=${ARG_MAX_LEN} "-DSEEDS=${seeds}"
      -P ${PROJECT_SOURCE_DIR}/cmake/run-fuzzer.cmake)
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()
