# cooptraj_add_fuzzer(<name> SOURCES <.cpp files> [INCLUDES <dirs>] [LIBS <-l flags>] [SEEDS <dirs or files>] [SECONDS n])
# Builds a libFuzzer harness with clang (-fsanitize=fuzzer,address,undefined),
# independently of the main GCC build, by compiling the listed sources
# directly (so the code under test is instrumented), into build/bin/<name>.
# Registers a ctest `fuzz.<name>` (label fuzz) that runs it for SECONDS
# (default 10) on a scratch corpus in build/fuzz/<name>, seeded from SEEDS.
# Without clang++ the fuzzer is skipped with a configure message; in a
# COOPTRAJ_SANITIZE build folder it is skipped silently.
find_program(COOPTRAJ_CLANGXX NAMES clang++ clang++-14)

function(cooptraj_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SECONDS" "SOURCES;INCLUDES;LIBS;SEEDS" ${ARGN})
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
  set(out ${CMAKE_BINARY_DIR}/bin/${name})
  set(flags -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${PROJECT_SOURCE_DIR}/common/core/include)
  foreach(dir ${ARG_INCLUDES})
    list(APPEND flags -I${dir})
  endforeach()
  set(sources)
  foreach(src ${ARG_SOURCES})
    get_filename_component(abs ${src} ABSOLUTE)
    list(APPEND sources ${abs})
  endforeach()
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${COOPTRAJ_CLANGXX} ${flags} ${sources} ${ARG_LIBS} -o ${out}
    DEPENDS ${sources}
    COMMENT "clang++ libFuzzer ${name}"
    VERBATIM)
  add_custom_target(${name} ALL DEPENDS ${out})
  set(corpus ${CMAKE_BINARY_DIR}/fuzz/${name})
  set(seeds)
  foreach(seed ${ARG_SEEDS})
    if(EXISTS ${seed})
      list(APPEND seeds ${seed})
    endif()
  endforeach()
  add_test(NAME fuzz.${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
      ${CMAKE_COMMAND} -DFUZZER=${out} -DCORPUS=${corpus} -DSECONDS=${ARG_SECONDS} "-DSEEDS=${seeds}"
      -P ${PROJECT_SOURCE_DIR}/cmake/run-fuzzer.cmake)
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()
