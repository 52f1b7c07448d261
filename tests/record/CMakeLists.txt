rangesift_test(test_record SOURCES format_test.cpp playback_test.cpp corpus_replay_test.cpp LIBS rangesift_record)
target_compile_definitions(test_record PRIVATE RANGESIFT_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/record_reader")
if(RANGESIFT_WITH_IMGCODECS)
  rangesift_test(test_record_import SOURCES import_test.cpp LIBS rangesift_record_images rangesift::opencv_imgcodecs
                 rangesift::opencv_core LABELS functional)
endif()
# Daemon -> taps -> recording -> playback daemon -> UDP results (starts its own RouDi; holds the "roudi" lock).
if(RANGESIFT_WITH_ICEORYX AND TARGET rangesiftd AND TARGET rangesift)
  add_test(NAME e2e_record_play
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_record_play.sh $<TARGET_FILE:rangesiftd> $<TARGET_FILE:rangesift>
                   ${CMAKE_BINARY_DIR}/config ${PROJECT_SOURCE_DIR})
  set_tests_properties(e2e_record_play PROPERTIES LABELS functional RESOURCE_LOCK roudi TIMEOUT 120)
endif()
