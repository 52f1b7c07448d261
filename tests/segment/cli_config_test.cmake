# `rangesift segment --config`: the daemon configuration's settings reach the segmenter. Run with
#   cmake -DRANGESIFT=... -DCOLOUR=... -DRANGE=... -DCONFIGS=... -P cli_config_test.cmake
# Each check compares the JSON output of two runs on the same real frame, so it fails if --config is ignored.
cmake_minimum_required(VERSION 3.25)  # string(JSON), quoted if() arguments are strings

function(run out_var)
  execute_process(COMMAND ${RANGESIFT} segment --color ${COLOUR} --range ${RANGE} --json ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "rangesift segment ${ARGN}: exit ${rc}\n${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

# "x,y,w,h;..." of one box field of every segment.
function(boxes json field out_var)
  string(JSON n LENGTH "${json}" segments)
  set(list "")
  if(n GREATER 0)
    math(EXPR last "${n} - 1")
    foreach(i RANGE ${last})
      string(JSON b GET "${json}" segments ${i} ${field})
      string(REPLACE " " "" b "${b}")
      list(APPEND list "${b}")
    endforeach()
  endif()
  set(${out_var} "${list}" PARENT_SCOPE)
endfunction()

run(plain --morph-open 2 --morph-close 0 --min-area 400 --bins 9 --ref-distance 3000)
run(base --config ${CONFIGS}/pcl_base.toml)
boxes("${plain}" box_colour plain_boxes)
boxes("${base}" box_colour base_boxes)
list(LENGTH base_boxes n_base)
if(n_base LESS 2)
  message(FATAL_ERROR "expected several segments on five_people with the base config, got ${n_base}:\n${base}")
endif()
if(NOT plain_boxes STREQUAL base_boxes)
  message(FATAL_ERROR "the same settings from the command line and from --config differ:\n${plain_boxes}\nvs\n${base_boxes}")
endif()

# bins = 3 from the file: reported and different segments.
run(bins3 --config ${CONFIGS}/pcl_bins3.toml)
string(JSON bins GET "${bins3}" bins)
if(NOT bins EQUAL 3)
  message(FATAL_ERROR "segment.bins = 3 in the config, output says bins = ${bins}")
endif()
boxes("${bins3}" box_range bins3_boxes)
boxes("${base}" box_range base_range)
if(bins3_boxes STREQUAL base_range)
  message(FATAL_ERROR "segment.bins = 3 did not change the segments: ${bins3_boxes}")
endif()
# A command-line option overrides the file's value.
run(bins3_cli9 --config ${CONFIGS}/pcl_bins3.toml --bins 9)
boxes("${bins3_cli9}" box_range cli9_boxes)
if(NOT cli9_boxes STREQUAL base_range)
  message(FATAL_ERROR "--bins 9 did not override segment.bins = 3: ${cli9_boxes} vs ${base_range}")
endif()

# min_area_px larger than the image: nothing is left.
run(huge --config ${CONFIGS}/pcl_min_area_huge.toml)
string(JSON n_huge LENGTH "${huge}" segments)
if(NOT n_huge EQUAL 0)
  message(FATAL_ERROR "segment.min_area_px = 1000000 still gave ${n_huge} segments")
endif()

# Pinhole calibration with a 60 mm baseline: same range boxes, colour boxes shifted by parallax.
run(pinhole --config ${CONFIGS}/pcl_pinhole.toml)
string(JSON cal GET "${pinhole}" calibration)
if(NOT cal STREQUAL "pinhole")
  message(FATAL_ERROR "[calibration] mode = pinhole, output says ${cal}")
endif()
boxes("${pinhole}" box_range pin_range)
boxes("${pinhole}" box_colour pin_colour)
if(NOT pin_range STREQUAL base_range)
  message(FATAL_ERROR "the calibration must not change the range boxes: ${pin_range} vs ${base_range}")
endif()
if(pin_colour STREQUAL base_boxes)
  message(FATAL_ERROR "the pinhole calibration did not change the colour boxes: ${pin_colour}")
endif()

# A bad value in the file: non-zero exit, message naming file, line and key.
execute_process(COMMAND ${RANGESIFT} segment --color ${COLOUR} --range ${RANGE} --config ${CONFIGS}/pcl_bad_focal.toml
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "a negative focal length in the config was accepted")
endif()
if(NOT err MATCHES "pcl_bad_focal.toml:34:[0-9]+: calibration.range.fx: -525: out of range")
  message(FATAL_ERROR "unclear error for a negative focal length:\n${err}")
endif()
if(NOT out STREQUAL "")
  message(FATAL_ERROR "a rejected config must print no segments:\n${out}")
endif()
message(STATUS "rangesift segment --config: ${n_base} segments; bins, min_area_px, pinhole and overrides all take effect")
