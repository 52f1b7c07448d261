rangesift_test(test_search SOURCES kernels_test.cpp exact_index_test.cpp searcher_test.cpp geometry_test.cpp
               LIBS rangesift_search rangesift_db)
# Real descriptors and recognition on real image pairs. Until the product SIFT is merged, descriptors come from
# OpenCV's SIFT (test reference only, never linked into the product).
if(TARGET rangesift::opencv_features2d AND TARGET rangesift::opencv_imgcodecs)
  rangesift_test(test_search_real SOURCES real_data_test.cpp
                 LIBS rangesift_search rangesift_db rangesift::opencv_features2d rangesift::opencv_imgcodecs
                      rangesift::opencv_imgproc rangesift::opencv_core
                 LABELS functional)
endif()
