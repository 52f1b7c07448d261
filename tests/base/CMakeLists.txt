rangesift_test(test_base SOURCES error_test.cpp log_test.cpp perf_counter_test.cpp thread_test.cpp
               LIBS rangesift_base)
rangesift_test(test_pool SOURCES pool_test.cpp LIBS rangesift_base LABELS concurrency)
