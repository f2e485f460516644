# libFuzzer targets (docs: tests/sanitize/run.sh builds and runs them under ASan and UBSan).
# Switched on with -DSABODEM_FUZZ=ON (the option is declared in the top-level CMakeLists.txt).
#
# Each fuzzer is also a ctest test, label `fuzz`: a 60 s smoke over its seed corpus that fails
# on any finding (libFuzzer exits non-zero on a crash, a sanitizer report, a leak, a timeout or
# an uncaught exception). Reproducers land in ${CMAKE_CURRENT_BINARY_DIR}/findings/.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "SABODEM_FUZZ=ON needs Clang (libFuzzer is part of Clang's compiler-rt); this is "
    "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}. Configure a separate tree with "
    "CC=clang-14 CXX=clang++-14, as tests/sanitize/run.sh does.")
endif()
if(NOT SABODEM_BUILD_SERVER)
  message(FATAL_ERROR "SABODEM_FUZZ=ON needs SABODEM_BUILD_SERVER=ON: both targets fuzz server code")
endif()
if(NOT SABODEM_SANITIZE)
  message(WARNING "SABODEM_FUZZ without SABODEM_SANITIZE: the fuzzers will see crashes only, "
                  "not memory errors or undefined behaviour")
endif()

# Coverage feedback needs the code under test instrumented, not only the fuzz target: with
# SABODEM_FUZZ the tree's libraries are built with libFuzzer's coverage (edge counters everywhere,
# comparison tracing in the parsers; CMakeLists.txt and server/CMakeLists.txt), and the fuzzers
# link them as every test does. The generated protobuf code is covered too, which costs little.

function(sabodem_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE sabodem_server_lib)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${SABODEM_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

sabodem_fuzzer(fuzz_case_json)
sabodem_fuzzer(fuzz_record_log)

add_executable(record_log_seeds record_log_seeds.cc)
target_link_libraries(record_log_seeds PRIVATE sabodem_server_lib)
target_include_directories(record_log_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(record_log_seeds PRIVATE ${SABODEM_WARNINGS})

# A dictionary of the case format's names, so that the mutator writes `"beam_levels":` in one
# step instead of finding it byte by byte: protobuf's JSON parser is not instrumented, so it
# gives the fuzzer no comparisons to learn the names from. Made from the .proto at configure
# time, so it follows the format.
set(case_proto ${PROJECT_SOURCE_DIR}/proto/sabodem/v1/case.proto)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${case_proto})
file(STRINGS ${case_proto} proto_lines REGEX "^[ \t]*[A-Za-z].*=[ \t]*[0-9]+[ \t]*[;\\[]")
set(dict "# generated from ${case_proto} by tests/fuzz/CMakeLists.txt\n")
foreach(t "{" "}" "[" "]" ":" "," "true" "false" "null" "\\\"NaN\\\"" "\\\"Infinity\\\""
          "\\\"-Infinity\\\"" "-0" "1e308" "-1e308" "4.9e-324" "2147483647" "2147483648"
          "-2147483649" "18446744073709551615" "\\\"\\\\u0000\\\"")
  string(APPEND dict "\"${t}\"\n")
endforeach()
set(names)
foreach(line IN LISTS proto_lines)
  string(REGEX MATCH "([A-Za-z_][A-Za-z0-9_]*)[ \t]*=[ \t]*[0-9]+" m "${line}")
  if(m)
    list(APPEND names ${CMAKE_MATCH_1})
  endif()
endforeach()
list(REMOVE_DUPLICATES names)
foreach(n IN LISTS names)
  if(n MATCHES "^[A-Z0-9_]+$")  # an enum value: a JSON string
    string(APPEND dict "\"\\\"${n}\\\"\"\n")
  else()
    string(APPEND dict "\"\\\"${n}\\\":\"\n")
  endif()
endforeach()
set(case_dict ${CMAKE_CURRENT_BINARY_DIR}/case_json.dict)
file(WRITE ${case_dict}.tmp "${dict}")
file(COPY_FILE ${case_dict}.tmp ${case_dict} ONLY_IF_DIFFERENT)

set(seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set(findings ${CMAKE_CURRENT_BINARY_DIR}/findings)
file(MAKE_DIRECTORY ${corpus}/case_json ${corpus}/record_log ${findings})

add_test(NAME fuzz.seed_corpus
  COMMAND ${CMAKE_COMMAND} -DCASES_DIR=${PROJECT_SOURCE_DIR}/cases -DSEEDS_DIR=${seeds}
    -DSEED_TOOL=$<TARGET_FILE:record_log_seeds> -DFINDINGS_DIR=${findings}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/seed_corpus.cmake)
set_tests_properties(fuzz.seed_corpus PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds)

# The first directory is where libFuzzer writes what it finds new; the seeds, second, stay as
# laid out. -timeout: an input that takes 20 s (a hang) is a finding too; the default is 20 min.
set(SABODEM_FUZZ_SECONDS 60 CACHE STRING "Length of each fuzz smoke test, seconds")
foreach(f case_json record_log)
  # -max_len: libFuzzer's default is the larger of 4 KiB and the largest seed, which for the logs
  # is the 50-record seed itself (7.6 KiB); room past it lets a damaged stretch sit between
  # whole records on both sides.
  if(f STREQUAL "case_json")
    set(extra -dict=${case_dict})
  else()
    set(extra -max_len=16384)
  endif()
  add_test(NAME fuzz.${f}
    COMMAND fuzz_${f} -max_total_time=${SABODEM_FUZZ_SECONDS} -timeout=20 -print_final_stats=1
      -artifact_prefix=${findings}/${f}- ${extra} ${corpus}/${f} ${seeds}/${f})
  math(EXPR limit "${SABODEM_FUZZ_SECONDS} * 3 + 120")
  set_tests_properties(fuzz.${f} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_seeds
    TIMEOUT ${limit})
endforeach()
