rangesift_fuzzer(datagram SOURCES ${CMAKE_CURRENT_LIST_DIR}/datagram_fuzz.cpp LIBS rangesift_net
                 CORPUS ${CMAKE_CURRENT_LIST_DIR}/corpus/datagram)
