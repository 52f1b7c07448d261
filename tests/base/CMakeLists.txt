rangesift_test(test_base SOURCES error_test.cpp pool_test.cpp log_test.cpp perf_counter_test.cpp thread_test.cpp
               LIBS rangesift_base)
