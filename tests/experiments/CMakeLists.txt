# laprob_experiments (hil/experiments): the statistics on synthetic data with known answers, the
# operator's hand, the experiments file, and short runs of both experiments against bounds
# (label experiments; the compensation's own tests are in tests/host/daemon).
if(NOT TARGET laprob_experiments)  # a configure without hil/
  return()
endif()
laprob_add_gtest(test_experiments
  SOURCES test_statistics.cpp test_hand.cpp test_setup.cpp test_short_runs.cpp
  LIBS laprob_experiments
  LABELS experiments)
target_compile_definitions(test_experiments PRIVATE LAPROB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Experiment A on other driving mechanisms by configuration only (issue 9): the generic-DH iiwa and
# the 6-axis UR5e (labels experiments, arms).
laprob_add_gtest(test_experiments_arms
  SOURCES test_arms.cpp
  LIBS laprob_experiments
  LABELS experiments arms)
target_compile_definitions(test_experiments_arms PRIVATE LAPROB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
