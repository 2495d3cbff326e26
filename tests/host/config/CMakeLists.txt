laprob_add_gtest(test_config_reader SOURCES test_config_reader.cpp LIBS laprob_config LABELS "daemon;config")
