tm_add_gtest(localization_test
  SOURCES localization_test.cpp assembly_test.cpp fix_gate_test.cpp degeneracy_test.cpp
  DEPS tm_localization tm_sim LABELS unit)
