set(LBDEM_VERSION_FILE ${CMAKE_CURRENT_BINARY_DIR}/Version.cpp)
add_custom_target(lbdem_version_file
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${LBDEM_VERSION_FILE}
                          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
                  BYPRODUCTS ${LBDEM_VERSION_FILE}
                  COMMENT "lbdem version and git commit")
add_library(lbdem_core Scene.cpp SceneKeys.cpp Log.cpp Signals.cpp ${LBDEM_VERSION_FILE})
add_dependencies(lbdem_core lbdem_version_file)
lbdem_module(lbdem_core core)
# Eigen is public: the installed core/Types.hpp (included by dem/Laws.hpp and dem/laws/) is
# Eigen's Vector2d; no other module links it. toml11 is header-only and private (no installed header
# includes it), so it stays out of the exported interface.
target_link_libraries(lbdem_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:toml11::toml11>)
target_compile_features(lbdem_core PUBLIC cxx_std_20) # the headers are C++20: so are its users
