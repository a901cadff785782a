# Benchmark programs: they print numbers and never pass or fail on a time.

# lbdem-bench-lbm: fluid-step MLUPS on periodic square lattices against a STREAM roofline.
add_executable(lbdem-bench-lbm BenchLbm.cpp)
target_link_libraries(lbdem-bench-lbm PRIVATE lbdem_sim)
# Keep the STREAM copy loop a vectorised loop with ordinary stores, as in the LBM kernel: GCC
# would otherwise turn it into a memcpy call (non-temporal stores for large arrays).
target_compile_options(lbdem-bench-lbm PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-tree-loop-distribute-patterns>)
set_target_properties(lbdem-bench-lbm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# lbdem-bench-dem: DEM particle-steps per second on a prepared bed, with and without bonds.
add_executable(lbdem-bench-dem BenchDem.cpp)
target_link_libraries(lbdem-bench-dem PRIVATE lbdem_sim)
set_target_properties(lbdem-bench-dem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# lbdem-bench-coupled: the JET geometry coupled with a bonded bed, against the fluid alone.
add_executable(lbdem-bench-coupled BenchCoupled.cpp)
target_link_libraries(lbdem-bench-coupled PRIVATE lbdem_sim)
set_target_properties(lbdem-bench-coupled PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# lbdem-bench-scaling: strong scaling of a scene continued from a checkpoint (the eroding jet test).
add_executable(lbdem-bench-scaling BenchScaling.cpp)
target_link_libraries(lbdem-bench-scaling PRIVATE lbdem_sim)
set_target_properties(lbdem-bench-scaling PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# lbdem-partition: strips against METIS block partitions (imbalance, halo bytes) for 2-4096 parts.
add_executable(lbdem-partition PartitionCompare.cpp)
target_link_libraries(lbdem-partition PRIVATE lbdem_decomposition lbdem_io)
set_target_properties(lbdem-partition PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
