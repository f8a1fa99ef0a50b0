add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(export)
add_subdirectory(bench)
