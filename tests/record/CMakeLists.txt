rangesift_test(test_record SOURCES format_test.cpp playback_test.cpp corpus_replay_test.cpp LIBS rangesift_record)
target_compile_definitions(test_record PRIVATE RANGESIFT_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/record_reader")
if(RANGESIFT_WITH_IMGCODECS)
  rangesift_test(test_record_import SOURCES import_test.cpp LIBS rangesift_record_images rangesift::opencv_imgcodecs
                 rangesift::opencv_core LABELS functional)
endif()
