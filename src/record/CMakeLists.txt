# Recording format (reader, writer) and the playback camera.
add_library(rangesift_record_format crc32c.cpp codec.cpp parser.cpp)
target_include_directories(rangesift_record_format PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_record_format PUBLIC rangesift_base PRIVATE rangesift_flags)
# zstd is optional (libzstd-dev): without it, compressed recordings are reported as unsupported.
pkg_check_modules(ZSTD IMPORTED_TARGET libzstd)
if(ZSTD_FOUND)
  target_compile_definitions(rangesift_record_format PRIVATE RANGESIFT_WITH_ZSTD=1)
  target_link_libraries(rangesift_record_format PRIVATE PkgConfig::ZSTD)
else()
  target_compile_definitions(rangesift_record_format PRIVATE RANGESIFT_WITH_ZSTD=0)
endif()

add_library(rangesift_record reader.cpp writer.cpp playback_camera.cpp)
target_include_directories(rangesift_record PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_record PUBLIC rangesift_record_format rangesift_base rangesift_camera
                      PRIVATE rangesift_flags)

# PNG import/export for the tools and tests (imgcodecs is never linked into the daemon).
if(RANGESIFT_WITH_IMGCODECS)
  add_library(rangesift_record_images image_files.cpp)
  target_link_libraries(rangesift_record_images PUBLIC rangesift_record PRIVATE rangesift::opencv_core
                        rangesift::opencv_imgcodecs rangesift_flags)
endif()
