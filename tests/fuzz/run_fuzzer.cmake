# One fuzz.<name> test: fuzz a fresh copy of the committed corpus for SECONDS with libFuzzer, under
# WORK (corpus/: the copy, grown by the run; artifacts/: crash-, leak-, timeout- and oom- inputs;
# fuzz.log: libFuzzer's whole output). Fails if libFuzzer reports anything (a non-zero exit).
#   cmake -DFUZZER=exe -DCORPUS=dir -DWORK=dir -DSECONDS=n -P run_fuzzer.cmake
foreach(v FUZZER CORPUS WORK SECONDS)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_fuzzer.cmake: -D${v}= is missing")
  endif()
endforeach()
file(GLOB seeds "${CORPUS}/*")
if(NOT seeds)
  message(FATAL_ERROR "run_fuzzer.cmake: the corpus ${CORPUS} is empty or missing")
endif()
file(REMOVE_RECURSE "${WORK}/corpus" "${WORK}/artifacts")
file(MAKE_DIRECTORY "${WORK}/corpus" "${WORK}/artifacts")
file(COPY ${seeds} DESTINATION "${WORK}/corpus")
execute_process(
  COMMAND "${FUZZER}" -max_total_time=${SECONDS} -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
          -artifact_prefix=${WORK}/artifacts/ "${WORK}/corpus"
  WORKING_DIRECTORY "${WORK}"
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE log ERROR_VARIABLE log)
file(WRITE "${WORK}/fuzz.log" "${log}")
# The summary: libFuzzer's last status line ("#N DONE cov: X ft: Y corp: ...") and its final stats.
string(REGEX MATCHALL "#[0-9]+[ \t]+DONE[^\n]*" done "${log}")
string(REGEX MATCHALL "stat::[^\n]*" stats "${log}")
list(JOIN stats "\n" stats)
if(rc EQUAL 0)
  message("${done}\n${stats}\nlog: ${WORK}/fuzz.log")
else()
  string(LENGTH "${log}" n)
  set(tail_from 0)
  if(n GREATER 12000)
    math(EXPR tail_from "${n} - 12000")
  endif()
  string(SUBSTRING "${log}" ${tail_from} -1 tail)
  file(GLOB found "${WORK}/artifacts/*")
  message(FATAL_ERROR "${FUZZER} failed (exit ${rc}); inputs in ${WORK}/artifacts: ${found}\n"
                      "--- end of ${WORK}/fuzz.log ---\n${tail}")
endif()
