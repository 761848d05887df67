# Runs one libFuzzer harness for SECONDS on a scratch CORPUS seeded from SEEDS
# (libFuzzer writes new inputs into the first corpus directory only, so the
# read-only seed folders are safe). Fails when the fuzzer finds a crash.
# MAX_LEN > 0 is passed as -max_len.
set(max_len)
if(MAX_LEN GREATER 0)
  set(max_len -max_len=${MAX_LEN})
endif()
file(MAKE_DIRECTORY ${CORPUS})
execute_process(
  COMMAND ${FUZZER} -max_total_time=${SECONDS} -rss_limit_mb=1024 -timeout=10 -print_final_stats=1 ${max_len}
          -artifact_prefix=${CORPUS}/ ${CORPUS} ${SEEDS}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzzer ${FUZZER} failed (exit ${rc}); crashing inputs are in ${CORPUS}")
endif()
