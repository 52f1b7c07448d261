rangesift_test(test_fusion SOURCES fuser_test.cpp LIBS rangesift_fusion)
