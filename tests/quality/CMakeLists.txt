# Label quality on the seeded corpus (issue 16, point 7; docs/label-quality.md). Needs cfgen synth (SUMO).
#   label_quality_corpus_build      runs scripts/label-corpus.sh into the build tree (ctest fixture)
#   label_quality_corpus_reference  cfgen audit --quality == the reference reading (label_quality_reference.py)
#   label_quality_corpus            the goal: experts flagged in <= CF_QUALITY_GOAL_FLAGGED_SCENES_PCT % of the
#                                   scenes, unsafe fallbacks in <= CF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT % of the
#                                   non-executable tuples.
# The goal is met since the sixth session (docs/label-quality.md: 1/133 scenes with a flagged expert, 0/409 unsafe
# fallbacks), so label_quality_corpus runs in CI like every other test and keeps the rates under the goal. Lower or
# raise it with -DCF_QUALITY_GOAL_FLAGGED_SCENES_PCT=... / -DCF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT=...
# The three tests carry the ctest label `label-corpus` (scripts/sanitize.sh leaves them out: SUMO and 133 scenes
# under ASan would take most of CI's budget); on their own: ctest --test-dir build -L label-corpus.
set(CF_QUALITY_GOAL_FLAGGED_SCENES_PCT 2 CACHE STRING
    "label_quality_corpus: most experts flagged, % of the corpus scenes (issue 16 goal: 2)")
set(CF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT 2 CACHE STRING
    "label_quality_corpus: most unsafe fallbacks, % of the non-executable tuples (issue 16 goal: 2)")

set(CF_LABEL_CORPUS_DIR "${CMAKE_CURRENT_BINARY_DIR}/label-corpus")
set(CF_QUALITY_PYTHON /usr/bin/python3)

add_test(NAME label_quality_corpus_build
  COMMAND ${CMAKE_COMMAND} -E env CFGEN=$<TARGET_FILE:cfgen>
          bash ${PROJECT_SOURCE_DIR}/scripts/label-corpus.sh ${CF_LABEL_CORPUS_DIR})
set_tests_properties(label_quality_corpus_build PROPERTIES FIXTURES_SETUP label_corpus TIMEOUT 900 LABELS label-corpus)

add_test(NAME label_quality_corpus_reference
  COMMAND ${CMAKE_COMMAND} -E chdir ${CF_LABEL_CORPUS_DIR}
          ${CF_QUALITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_reference.py $<TARGET_FILE:cfgen>
          tuples/grid.jsonl tuples/spider.jsonl tuples/fabriksgatan.jsonl tuples/e6mini.jsonl tuples/bench2drive.jsonl)
set_tests_properties(label_quality_corpus_reference PROPERTIES FIXTURES_REQUIRED label_corpus LABELS label-corpus)

add_test(NAME label_quality_corpus
  COMMAND ${CF_QUALITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_goal.py ${CF_LABEL_CORPUS_DIR}/quality.json
          ${CF_QUALITY_GOAL_FLAGGED_SCENES_PCT} ${CF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT})
set_tests_properties(label_quality_corpus PROPERTIES FIXTURES_REQUIRED label_corpus LABELS label-corpus)
