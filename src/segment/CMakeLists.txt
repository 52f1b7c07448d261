# Range segmentation, range->colour projection and segment rescaling (thesis 8.2, 8.3).
add_library(rangesift_segment calibration.cpp median.cpp segmenter.cpp rescaler.cpp range_decode.cpp external_boxes.cpp
                              binary_morphology.cpp mask_bits_simd.cpp area_shrink.cpp
                              grey_simd.cpp grey_area_shrink.cpp grey_area_simd.cpp)
# Bit-exact with OpenCV's float arithmetic: no fused multiply-add where OpenCV's baseline build has none.
set_source_files_properties(area_shrink.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# GreyAreaShrink's SIMD and scalar horizontal step must round alike on every target: no contraction into FMA.
set_source_files_properties(grey_area_simd.cpp grey_area_shrink.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(rangesift_segment PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_segment PUBLIC rangesift_base rangesift::opencv_core rangesift::opencv_imgproc
                      PRIVATE Eigen3::Eigen PkgConfig::HWY rangesift_flags)

# Synthetic ToF scenes with known boxes, for tests and benchmarks only (never linked into the product).
add_library(rangesift_segment_synthetic synthetic_scene.cpp)
target_include_directories(rangesift_segment_synthetic PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_segment_synthetic PUBLIC rangesift_segment PRIVATE rangesift_flags)
