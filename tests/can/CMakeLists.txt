jointd_add_test(can_codec_test SOURCES codec_test.cpp LIBS jointd_can_codec jointd_hal)
jointd_add_test(can_board_test SOURCES board_simulator_test.cpp can_sim_test.cpp
                LIBS jointd_can_board_sim)
