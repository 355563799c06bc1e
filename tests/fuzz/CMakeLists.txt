# Corpus replay: part of the normal (and sanitizer) test suite.
add_executable(fuzz_corpus_tests corpus_replay_test.cpp)
target_link_libraries(fuzz_corpus_tests PRIVATE vibrobed::scene GTest::gtest_main)
target_compile_options(fuzz_corpus_tests PRIVATE ${VIBROBED_WARNINGS})
target_compile_definitions(fuzz_corpus_tests PRIVATE VIBROBED_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus"
                                                     VIBROBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(fuzz_corpus_tests PROPERTIES LABELS "fuzz;core")

# libFuzzer targets: cmake -DVIBROBED_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ (see tools/fuzz.sh).
if(VIBROBED_FUZZ)
  foreach(target scene_fuzzer campaign_fuzzer)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE vibrobed::scene)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
