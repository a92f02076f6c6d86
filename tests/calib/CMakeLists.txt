mocapi_add_test(test_calib
  SOURCES test_dlt.cpp test_calib_file.cpp test_refine.cpp
  LIBS mocapi_fw mocapi::cli11
  LABELS firmware)
