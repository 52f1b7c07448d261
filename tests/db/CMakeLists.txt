rangesift_test(test_db SOURCES database_test.cpp LIBS rangesift_db)
