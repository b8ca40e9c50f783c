add_library(jointd_hal STATIC registry.cpp)
target_include_directories(jointd_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
