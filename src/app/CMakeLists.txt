add_executable(lbdem main.cpp)
target_link_libraries(lbdem PRIVATE lbdem_sim)
set_target_properties(lbdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
