# Benchmarks are plain executables, not tests: run them by hand (Release build) and record the
# figures in docs/benchmarks.md.
add_executable(bench_features bench_features.cpp)
target_link_libraries(bench_features PRIVATE orate::audio PkgConfig::SNDFILE benchmark::benchmark)
orate_apply_warnings(bench_features)

# Accuracy of the speech front end (alignment, confidence, recognition); prints Markdown tables.
#   build/bench/eval_speech --data ../shared/data
add_executable(eval_speech eval_speech.cpp)
target_link_libraries(eval_speech PRIVATE orate::speech nlohmann_json::nlohmann_json)
orate_apply_warnings(eval_speech)

add_executable(bench_video bench_video.cpp)
target_link_libraries(bench_video PRIVATE orate::video benchmark::benchmark)
orate_apply_warnings(bench_video)

# Lip sync without a learned model: bilabial closure on synthetic speech, other articulation
# rules, and speed for 60 s of speech; prints Markdown tables.
#   build/bench/eval_face [--fps 30]
add_executable(eval_face eval_face.cpp)
target_link_libraries(eval_face PRIVATE orate::face)
orate_apply_warnings(eval_face)

# Accuracy (labelled sets in tests/text/data) and speed of the text analysis; prints Markdown.
#   build/bench/eval_text [--mistakes] | build/bench/eval_text --text "Turn left."
add_executable(eval_text eval_text.cpp)
target_link_libraries(eval_text PRIVATE orate::text)
target_compile_definitions(eval_text PRIVATE ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
orate_apply_warnings(eval_text)

# Motion module on the ZEGGS take: BVH read/write, forward kinematics, motion strength.
#   build/bench/bench_motion   (finds the take through ORATE_DATA_DIR)
add_executable(bench_motion bench_motion.cpp)
target_link_libraries(bench_motion PRIVATE orate::motion benchmark::benchmark)
target_compile_definitions(bench_motion PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}")
orate_apply_warnings(bench_motion)

# Avatar loading (glTF/GLB with tinygltf) on the shared Ready Player Me avatar.
#   build/bench/bench_avatar   (finds the avatar through ORATE_DATA_DIR)
add_executable(bench_avatar bench_avatar.cpp)
target_link_libraries(bench_avatar PRIVATE orate::avatar benchmark::benchmark)
target_compile_definitions(bench_avatar PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}")
orate_apply_warnings(bench_avatar)

# Motion database build on 10 minutes of mocap (ZEGGS take linked 3x + Bandai gestures).
#   build/bench/bench_body   (finds the mocap through ORATE_DATA_DIR)
add_executable(bench_body bench_body.cpp)
target_link_libraries(bench_body PRIVATE orate::body benchmark::benchmark)
target_compile_definitions(bench_body PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}"
  ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
orate_apply_warnings(bench_body)

# Body acceptance figures (issue 4): rhythm on the ZEGGS take half against half (with the human
# reference, a random walk and reversed audio), roughness, skating, diversity, semantic coverage.
#   build/bench/eval_body [--seeds 3]   (finds the mocap through ORATE_DATA_DIR)
add_executable(eval_body eval_body.cpp)
target_link_libraries(eval_body PRIVATE orate::pipeline)
target_compile_definitions(eval_body PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}"
                                             ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
orate_apply_warnings(eval_body)
# The bench measures what the CLI makes (issue 18, item 7): eval_body and orate animate plan the
# same motion for one text and seed (registered here, where eval_body is defined).
if(ORATE_BUILD_TESTS)
  add_test(NAME cli_bench_agreement
    COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_bench_agreement.sh $<TARGET_FILE:orate>
            $<TARGET_FILE:eval_body> ${PROJECT_BINARY_DIR}/tests/cli/work-agreement)
  set_tests_properties(cli_bench_agreement PROPERTIES LABELS "integration" TIMEOUT 600)
endif()

# The learned lip model on FACEGOOD by cross-validation (trains, so it links libtorch).
#   build/bench/eval_lip_facegood [--validate] [--steps N] [--fold K] [--speeds F,F|none] ...
if(TARGET orate_train)
  add_executable(eval_lip_facegood eval_lip_facegood.cpp)
  target_link_libraries(eval_lip_facegood PRIVATE orate::train)
  target_compile_definitions(eval_lip_facegood PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}")
  orate_apply_warnings(eval_lip_facegood)
  # The learned upper face on held-out sentence groups: the committed weights through the Eigen
  # runtime against the prosody targets (the corpus comes from orate::train, hence libtorch).
  #   build/bench/eval_upper_face [--weights FILE] [--groups 008,009] [--seeds 11,12,13]
  add_executable(eval_upper_face eval_upper_face.cpp)
  target_link_libraries(eval_upper_face PRIVATE orate::train)
  target_compile_definitions(eval_upper_face PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}"
                                                     ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  orate_apply_warnings(eval_upper_face)
endif()

# The face beyond the lips (issue 6): intention expressions on the labelled text sets, blink
# statistics, weight ranges and per-frame changes, closure before/after fusion, seeds, speed.
#   build/bench/eval_face_layers [--seeds 30]
add_executable(eval_face_layers eval_face_layers.cpp)
target_link_libraries(eval_face_layers PRIVATE orate::pipeline)
target_compile_definitions(eval_face_layers PRIVATE ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
orate_apply_warnings(eval_face_layers)

# Rendering speed (each camera and size) and render + encode of 60 s of speech to MP4 on the
# shared avatar with the ZEGGS + Bandai database; prints Markdown tables.
#   build/bench/bench_render [--frames 150] [--seconds 60] [--msaa 4] [--keep out.mp4]
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE orate::pipeline orate::render)
target_compile_definitions(bench_render PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}"
  ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
orate_apply_warnings(bench_render)

# Lip sync in the rendered MP4: the mouth region's darkness decoded back from the file (ffmpeg)
# against jawOpen and the decoded speech; prints a Markdown table.
#   build/bench/eval_video_sync [--camera face] [--width 640 --height 360] [--keep DIR]
add_executable(eval_video_sync eval_video_sync.cpp)
target_link_libraries(eval_video_sync PRIVATE orate::pipeline orate::render)
target_compile_definitions(eval_video_sync PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}")
orate_apply_warnings(eval_video_sync)

# The built-in avatar (issue 8): generation time and size, elbow and wrist volume and hands
# inside the torso over every gesture of the built-in library; prints Markdown.
#   build/bench/eval_avatar [--runs 3] [--seeds 2]
add_executable(eval_avatar eval_avatar.cpp)
target_link_libraries(eval_avatar PRIVATE orate::avatar orate::body)
target_compile_definitions(eval_avatar PRIVATE ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
orate_apply_warnings(eval_avatar)

# The machine's own timer wake-up jitter at 30 fps, and with --work the stalls of a running thread
# (a fixed 0.5 ms computation timed): the floor under the live server's late-frame counts
# (bench/serve_bench.mjs; docs/benchmarks.md, "Live server").
#   build/bench/timer_jitter [--seconds 60] [--work]
add_executable(timer_jitter timer_jitter.cpp)
orate_apply_warnings(timer_jitter)

# The live server's pause search per chunk of client audio without pauses: rescanning against
# server::PauseFinder (docs/benchmarks.md, "Live server").
#   build/bench/pause_cut_bench [--seconds 120] [--rate 16000]
add_executable(pause_cut_bench pause_cut_bench.cpp)
target_link_libraries(pause_cut_bench PRIVATE orate::server)
orate_apply_warnings(pause_cut_bench)
