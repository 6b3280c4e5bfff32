add_subdirectory(dataset)
add_subdirectory(kitti)
add_subdirectory(weights)
add_subdirectory(model)
