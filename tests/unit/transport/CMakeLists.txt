saegt_unit_test(transport_test codec_test.cpp msg_json_test.cpp protocol_test.cpp region_delta_test.cpp
                shared_memory_test.cpp fatal_signal_test.cpp)
target_link_libraries(transport_test PRIVATE saegt_transport)
