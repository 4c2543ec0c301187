orate_library(speech
  SOURCES phonemes.cpp speech_track.cpp track_builder.cpp espeak_engine.cpp flite_engine.cpp tts.cpp
          pocketsphinx.cpp dtw.cpp align.cpp
  PUBLIC_DEPS orate::audio orate::text
  PRIVATE_DEPS orate_pocketsphinx ${ESPEAK_NG_LIBRARY} ${FLITE_SLT_LIBRARY} ${FLITE_KAL_LIBRARY}
               ${FLITE_USENGLISH_LIBRARY} ${FLITE_CMULEX_LIBRARY} ${FLITE_LIBRARY} Threads::Threads)
target_include_directories(orate_speech PRIVATE ${ESPEAK_NG_INCLUDE_DIR} ${FLITE_INCLUDE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(orate_speech PRIVATE
  ORATE_POCKETSPHINX_MODEL_DIR="${ORATE_POCKETSPHINX_MODEL_DIR}")
