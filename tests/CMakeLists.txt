add_subdirectory(support)
add_subdirectory(toolchain)
add_subdirectory(layering)
add_subdirectory(models)
