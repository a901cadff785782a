add_library(lbdem_core Scene.cpp Log.cpp Signals.cpp)
target_include_directories(lbdem_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(lbdem_core PUBLIC Eigen3::Eigen PRIVATE toml11::toml11)
