rangesift_test(test_sift SOURCES sifter_test.cpp LIBS rangesift_sift rangesift::opencv_imgproc)
target_include_directories(test_sift PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/counting_allocator.hpp

# Quality against the references on the Oxford pairs (OpenCV features2d and VLFeat: test-only dependencies).
if(RANGESIFT_REFERENCES AND TARGET rangesift::opencv_features2d AND TARGET rangesift::opencv_imgcodecs AND VLFEAT_LIBRARY)
  add_library(rangesift_sift_reference STATIC sift_eval.cpp sift_references.cpp)
  target_include_directories(rangesift_sift_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${VLFEAT_INCLUDE_DIR})
  target_link_libraries(rangesift_sift_reference PUBLIC rangesift_sift rangesift::opencv_features2d
                        rangesift::opencv_imgproc rangesift::opencv_core ${VLFEAT_LIBRARY} PRIVATE rangesift_flags)
  rangesift_test(test_sift_quality SOURCES quality_test.cpp
                 LIBS rangesift_sift_reference rangesift::opencv_imgcodecs LABELS functional)
endif()
