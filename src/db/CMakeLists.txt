# Object database: the versioned, mmap'ed .rsdb file (format.hpp), its validating reader and atomic writer.
add_library(rangesift_db checksum.cpp database.cpp builder.cpp)
target_include_directories(rangesift_db PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_db PUBLIC rangesift_base PRIVATE rangesift_flags)
