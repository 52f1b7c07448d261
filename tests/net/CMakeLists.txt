rangesift_test(test_net SOURCES protocol_test.cpp udp_test.cpp LIBS rangesift_net)
