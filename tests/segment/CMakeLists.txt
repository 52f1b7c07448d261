rangesift_test(test_segment SOURCES median_test.cpp calibration_test.cpp segmenter_test.cpp rescaler_test.cpp
               external_boxes_test.cpp grey_area_shrink_test.cpp
               LIBS rangesift_segment rangesift_segment_synthetic PkgConfig::HWY)
if(RANGESIFT_WITH_IMGCODECS)
  # Real RGB-D frames from ../shared/data (PNG/JPEG decoding is test-only here).
  rangesift_test(test_segment_data SOURCES real_data_test.cpp
                 LIBS rangesift_segment rangesift::opencv_imgcodecs LABELS functional)
endif()
if(RANGESIFT_WITH_IMGCODECS AND TARGET rangesift)
  # The CLI verb end to end on a real frame, and its error paths (non-zero exit, message on stderr).
  set(_pcl ${PROJECT_SOURCE_DIR}/../shared/data/pcl_organized_rgbd/converted)
  add_test(NAME cli_segment_json COMMAND rangesift segment --color ${_pcl}/five_people_rgb.png
           --range ${_pcl}/five_people_depth_mm.png --ground-slope 0.0015 --json
           --annotate ${CMAKE_CURRENT_BINARY_DIR}/five_people_annotated.png)
  set_tests_properties(cli_segment_json PROPERTIES LABELS functional PASS_REGULAR_EXPRESSION "\"segments\": \\[")
  add_test(NAME cli_segment_bad_unit COMMAND rangesift segment --color ${_pcl}/five_people_rgb.png
           --range ${_pcl}/five_people_depth_mm.png --range-unit furlongs)
  set_tests_properties(cli_segment_bad_unit PROPERTIES LABELS functional WILL_FAIL TRUE)
  add_test(NAME cli_segment_bad_bins COMMAND rangesift segment --color ${_pcl}/five_people_rgb.png
           --range ${_pcl}/five_people_depth_mm.png --bins 0)
  set_tests_properties(cli_segment_bad_bins PROPERTIES LABELS functional WILL_FAIL TRUE)
  add_test(NAME cli_segment_colour_as_range COMMAND rangesift segment --color ${_pcl}/five_people_rgb.png
           --range ${_pcl}/five_people_rgb.png --range-unit m)
  set_tests_properties(cli_segment_colour_as_range PROPERTIES LABELS functional)
  # --config: the daemon configuration's segment/rescale/calibration values change the output (bins, min area,
  # pinhole parallax), command-line options override them, a bad value is a clear error.
  add_test(NAME cli_segment_config
           COMMAND ${CMAKE_COMMAND} -DRANGESIFT=$<TARGET_FILE:rangesift> -DCOLOUR=${_pcl}/five_people_rgb.png
                   -DRANGE=${_pcl}/five_people_depth_mm.png -DCONFIGS=${CMAKE_CURRENT_SOURCE_DIR}/configs
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_config_test.cmake)
  set_tests_properties(cli_segment_config PROPERTIES LABELS functional)
endif()
