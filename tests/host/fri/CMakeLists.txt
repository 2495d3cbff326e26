# The arm link (host/fri) and the iiwa simulator (hil/iiwa_sim), label fri.
laprob_add_gtest(test_fri_codec
  SOURCES test_fri_codec.cpp
  LIBS laprob_fri
  LABELS fri)

laprob_add_gtest(test_fri_guard
  SOURCES test_fri_guard.cpp
  LIBS laprob_fri
  LABELS fri)

laprob_add_gtest(test_iiwa_sim
  SOURCES test_iiwa_sim.cpp
  LIBS laprob_iiwa_sim
  LABELS fri)

laprob_add_gtest(test_fri_lockstep
  SOURCES test_fri_lockstep.cpp
  LIBS laprob_iiwa_sim
  LABELS fri)

laprob_add_gtest(test_fri_loopback
  SOURCES test_fri_loopback.cpp
  LIBS laprob_iiwa_sim
  LABELS fri)

# The arm link with a 6-axis arm (issue 9): codec, guard, client against the simulator with the
# UR5e's joints (labels fri, arms).
laprob_add_gtest(test_fri_six_joints
  SOURCES test_fri_six_joints.cpp
  LIBS laprob_iiwa_sim
  LABELS fri arms)
