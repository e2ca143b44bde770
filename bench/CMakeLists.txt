add_executable(ewa_quality quality.cpp)
target_link_libraries(ewa_quality PRIVATE ewa ewa_scenes)
