// The face commands of the CLI: `orate train face` and `orate train upper-face` (run the
// orate-train binary beside this one, so the runtime never links libtorch), `orate eval face`, and
// the animate options choosing the lip model and the upper-face model. main.cpp adds them and asks
// run_face_commands() whether one was parsed.
#pragma once

#include <CLI/CLI.hpp>

#include "orate/face/upper_face_model.hpp"
#include "orate/pipeline/animate.hpp"

namespace orate::cli {

// `train face` and `train upper-face` under a new `train` command; `face` under the existing
// `eval` command.
void add_face_commands(CLI::App& app, CLI::App& eval);

// --lip-model coarticulation|learned|auto, --lip-weights FILE and --upper-face-model FILE on a
// command that animates.
void add_lip_model_options(CLI::App& command);
// Sets the request's lip and upper-face models from those options; the weights stay loaded for
// the process.
void apply_lip_model_options(pipeline::AnimateRequest& request);

// Runs the face command that was parsed and returns true; false when none was. Throws
// orate::Error on failure (main prints it).
bool run_face_commands(bool quiet);

}  // namespace orate::cli
