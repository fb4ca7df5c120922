# Unit tests for roachlab_protocol (label: unit). natnet_test reads the real Motive captures from
# ${ROACHLAB_SHARED_DIR}/data/natnet-captures and fails clearly when they are missing.
# Run them all: ctest -R '^(Protocol|Xbee|Robot|NatNet)' (test suites are named with those prefixes).
roachlab_add_gtest(protocol_bytes_test SOURCES bytes_test.cpp LIBS roachlab_protocol LABELS unit)
roachlab_add_gtest(protocol_xbee_test SOURCES xbee_test.cpp LIBS roachlab_protocol LABELS unit)
roachlab_add_gtest(protocol_robot_payload_test SOURCES robot_payload_test.cpp
                   LIBS roachlab_protocol LABELS unit)
roachlab_add_gtest(protocol_natnet_test SOURCES natnet_test.cpp LIBS roachlab_protocol LABELS unit)
