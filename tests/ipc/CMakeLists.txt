rangesift_test(test_ipc SOURCES spsc_ring_test.cpp freshest_ring_test.cpp wake_signal_test.cpp
               arrival_anticipator_test.cpp
               LIBS rangesift_ipc LABELS concurrency)
