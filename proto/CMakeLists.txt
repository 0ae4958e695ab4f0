# proto/: the versioned wire protocol between master and workers (docs/protocol.md): the messages,
# their framing, and the conversion of the evaluation contract (common/evaluation.h) to and from them.
add_library(chainlab_proto STATIC chainlab.proto wire.cc evaluation_wire.cc)
protobuf_generate(TARGET chainlab_proto LANGUAGE cpp)
target_include_directories(chainlab_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(chainlab_proto PUBLIC protobuf::libprotobuf chainlab_common)

# CurveZMQ key files and allow-lists, and the handshake monitor (docs/security.md).
add_library(chainlab_curve STATIC curve_keys.cc handshake_monitor.cc)
target_include_directories(chainlab_curve PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(chainlab_curve PUBLIC chainlab_common cppzmq)
