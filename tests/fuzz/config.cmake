rangesift_fuzzer(config SOURCES ${CMAKE_CURRENT_LIST_DIR}/config_fuzz.cpp LIBS rangesift_config
                 CORPUS ${CMAKE_CURRENT_LIST_DIR}/corpus/config)
