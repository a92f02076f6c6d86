# Exports of a replayed motion: BVH (firmware/src/take/bvh_writer.hpp).
mocapi_add_test(export_bvh SOURCES test_bvh_writer.cpp LIBS mocapi_fw LABELS firmware)
