tm_add_gtest(core_test SOURCES core_test.cpp text_test.cpp DEPS tm_core LABELS unit)
