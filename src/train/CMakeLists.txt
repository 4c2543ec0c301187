# Offline training (libtorch). Only orate-train and the training tests link it; the runtime
# `orate` binary runs `orate-train` for `orate train face` and never links libtorch.
orate_library(train
  SOURCES corpus.cpp sentences.cpp lip_trainer.cpp upper_face_corpus.cpp upper_face_trainer.cpp
  PUBLIC_DEPS orate::face
  # pipeline: the upper-face corpus analyses its speech (text cues) for the prosody targets.
  PRIVATE_DEPS torch orate::pipeline nlohmann_json::nlohmann_json)
# OpenBLAS threads fight torch's own (docs/dependencies.md): tools/test.sh and orate-train set
# OPENBLAS_NUM_THREADS=1.
add_executable(orate-train orate_train.cpp)
target_link_libraries(orate-train PRIVATE orate::train CLI11::CLI11)
orate_apply_warnings(orate-train)
orate_apply_sanitizers(orate-train)
set_target_properties(orate-train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
