# Test helpers shared by every test executable.
add_library(visforce_test_support STATIC no_allocation.cpp)
target_include_directories(visforce_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(visforce_test_support PUBLIC GTest::gtest)
