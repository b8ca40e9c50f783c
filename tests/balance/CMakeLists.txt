jointd_add_test(balance_test SOURCES support_polygon_test.cpp balance_estimator_test.cpp
                LIBS jointd_balance)
