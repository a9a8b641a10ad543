# Label quality on the seeded corpus (issue 16, point 7; docs/label-quality.md). Needs cfgen synth (SUMO).
#   label_quality_corpus_build      runs scripts/label-corpus.sh into the build tree (ctest fixture)
#   label_quality_corpus_reference  cfgen audit --quality == the reference reading (label_quality_reference.py)
#   label_quality_corpus            the goal: experts flagged in <= CF_QUALITY_GOAL_FLAGGED_SCENES_PCT % of the
#                                   scenes, unsafe fallbacks in <= CF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT % of the
#                                   non-executable tuples.
# The goal test carries the ctest label `quality-goal`. It fails until the label fixes of issue 16 (points 1-6:
# blocked-lane scope, stop-line rule, reactive followers, fallback search, invariance, lane topology) are
# merged; scripts/test.sh leaves that label out until then (CF_CTEST_EXCLUDE_LABELS). Run it on its own with
#   ctest --test-dir build -L quality-goal --output-on-failure
# and lower or raise the goal with -DCF_QUALITY_GOAL_FLAGGED_SCENES_PCT=... / -DCF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT=...
set(CF_QUALITY_GOAL_FLAGGED_SCENES_PCT 2 CACHE STRING
    "label_quality_corpus: most experts flagged, % of the corpus scenes (issue 16 goal: 2)")
set(CF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT 2 CACHE STRING
    "label_quality_corpus: most unsafe fallbacks, % of the non-executable tuples (issue 16 goal: 2)")

set(CF_LABEL_CORPUS_DIR "${CMAKE_CURRENT_BINARY_DIR}/label-corpus")
set(CF_QUALITY_PYTHON /usr/bin/python3)

add_test(NAME label_quality_corpus_build
  COMMAND ${CMAKE_COMMAND} -E env CFGEN=$<TARGET_FILE:cfgen>
          bash ${PROJECT_SOURCE_DIR}/scripts/label-corpus.sh ${CF_LABEL_CORPUS_DIR})
set_tests_properties(label_quality_corpus_build PROPERTIES FIXTURES_SETUP label_corpus TIMEOUT 900)

add_test(NAME label_quality_corpus_reference
  COMMAND ${CMAKE_COMMAND} -E chdir ${CF_LABEL_CORPUS_DIR}
          ${CF_QUALITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_reference.py $<TARGET_FILE:cfgen>
          tuples/grid.jsonl tuples/spider.jsonl tuples/fabriksgatan.jsonl tuples/e6mini.jsonl tuples/bench2drive.jsonl)
set_tests_properties(label_quality_corpus_reference PROPERTIES FIXTURES_REQUIRED label_corpus)

add_test(NAME label_quality_corpus
  COMMAND ${CF_QUALITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_goal.py ${CF_LABEL_CORPUS_DIR}/quality.json
          ${CF_QUALITY_GOAL_FLAGGED_SCENES_PCT} ${CF_QUALITY_GOAL_UNSAFE_FALLBACKS_PCT})
set_tests_properties(label_quality_corpus PROPERTIES FIXTURES_REQUIRED label_corpus LABELS quality-goal)

# Regression bound (no label: runs in CI): the rates measured after the fifth session's label fixes
# (docs/label-quality.md: 6.8 % of the scenes with a flagged expert, 0.0 % unsafe fallbacks; before them 14.3 % and
# 22.2 %), rounded up. Lower these as the remaining cases are fixed; the goal itself is label_quality_corpus above
# (met for the fallbacks, not for the experts).
set(CF_QUALITY_BOUND_FLAGGED_SCENES_PCT 7 CACHE STRING "label_quality_corpus_regression: experts flagged bound (%)")
set(CF_QUALITY_BOUND_UNSAFE_FALLBACKS_PCT 2 CACHE STRING "label_quality_corpus_regression: unsafe fallbacks bound (%)")
add_test(NAME label_quality_corpus_regression
  COMMAND ${CF_QUALITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_goal.py ${CF_LABEL_CORPUS_DIR}/quality.json
          ${CF_QUALITY_BOUND_FLAGGED_SCENES_PCT} ${CF_QUALITY_BOUND_UNSAFE_FALLBACKS_PCT})
set_tests_properties(label_quality_corpus_regression PROPERTIES FIXTURES_REQUIRED label_corpus)
