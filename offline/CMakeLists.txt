add_subdirectory(sim)
add_subdirectory(labels)
add_subdirectory(render)
add_subdirectory(cli)
