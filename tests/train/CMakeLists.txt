# The trainer (libtorch): readers, a smoke training, parity of the runtime with libtorch.
orate_test(test_train SOURCES test_train.cpp DEPS orate::train LABELS integration)
