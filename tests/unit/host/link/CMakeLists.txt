# host/link: the names of the wire vocabulary and the world TCP <-> wire flange pose conversion.
gk_test(test_host_link SOURCES test_vocabulary.cpp test_wire_pose.cpp DEPS gk_host_link LABELS host)
