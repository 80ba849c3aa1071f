add_library(perimeter_sim batch_kernel.cpp body_model.cpp body_registry.cpp reference_swarm.cpp quadrotor_swarm.cpp record_queue.cpp simulation.cpp spacing_ring.cpp swarm_engine.cpp vehicle_pipeline.cpp)
target_link_libraries(perimeter_sim PUBLIC perimeter_config perimeter_control perimeter_dynamics perimeter_metrics perimeter_sensing PRIVATE perimeter_options hwy::hwy)
# Highway's foreach_target.h includes the file once per vector target: it
# cannot share a unity batch with other sources.
set_source_files_properties(batch_kernel.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

perimeter_add_test(reference_swarm_test reference_swarm_test.cpp LIBS perimeter_sim)
perimeter_add_test(quadrotor_swarm_test quadrotor_swarm_test.cpp LIBS perimeter_sim)
perimeter_add_test(swarm_engine_test swarm_engine_test.cpp LIBS perimeter_sim)
perimeter_add_test(simulation_test simulation_test.cpp LIBS perimeter_sim)
perimeter_add_test(sensing_sim_test sensing_sim_test.cpp LIBS perimeter_sim)
perimeter_add_test(batch_kernel_test batch_kernel_test.cpp LIBS perimeter_sim perimeter_curve)
