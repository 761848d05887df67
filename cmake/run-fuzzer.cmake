# Runs one libFuzzer harness for SECONDS on a scratch CORPUS seeded from SEEDS
# (libFuzzer writes new inputs into the first corpus directory only, so the
# read-only seed folders are safe). Fails when the fuzzer finds a crash.
file(MAKE_DIRECTORY ${CORPUS})
execute_process(
  COMMAND ${FUZZER} -max_total_time=${SECONDS} -rss_limit_mb=1024 -timeout=10 -print_final_stats=1
          -artifact_prefix=${CORPUS}/ ${CORPUS} ${SEEDS}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzzer ${FUZZER} failed (exit ${rc}); crashing inputs are in ${CORPUS}")
endif()
