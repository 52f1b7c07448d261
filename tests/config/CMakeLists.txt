rangesift_test(test_config SOURCES config_test.cpp LIBS rangesift_config)
