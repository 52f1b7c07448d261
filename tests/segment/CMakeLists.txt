rangesift_test(test_segment SOURCES median_test.cpp calibration_test.cpp segmenter_test.cpp rescaler_test.cpp
               LIBS rangesift_segment rangesift_segment_synthetic)
if(RANGESIFT_WITH_IMGCODECS)
  # Real RGB-D frames from ../shared/data (PNG/JPEG decoding is test-only here).
  rangesift_test(test_segment_data SOURCES real_data_test.cpp
                 LIBS rangesift_segment rangesift::opencv_imgcodecs LABELS functional)
endif()
