# The fuzz tests' fixture: lays out the seed corpora in the build tree (cmake -P, run by ctest).
# Seeds are rebuilt on every run, so a case file edited or added in cases/ is picked up, and
# nothing the fuzzers find is ever mixed into them (their finds go to corpus/, beside).
#   -DCASES_DIR=... -DSEEDS_DIR=... -DSEED_TOOL=... -DFINDINGS_DIR=...
foreach(v CASES_DIR SEEDS_DIR SEED_TOOL FINDINGS_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "seed_corpus.cmake: -D${v}= is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${SEEDS_DIR}")
file(MAKE_DIRECTORY "${SEEDS_DIR}/case_json" "${SEEDS_DIR}/record_log" "${FINDINGS_DIR}")
file(GLOB cases "${CASES_DIR}/*.json")
if(NOT cases)
  message(FATAL_ERROR "seed_corpus.cmake: no case files in ${CASES_DIR}")
endif()
file(COPY ${cases} DESTINATION "${SEEDS_DIR}/case_json")
execute_process(COMMAND "${SEED_TOOL}" "${SEEDS_DIR}/record_log" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "seed_corpus.cmake: ${SEED_TOOL} failed (${rc})")
endif()
list(LENGTH cases n)
message(STATUS "seeds: ${n} case files, 3 record logs in ${SEEDS_DIR}")
