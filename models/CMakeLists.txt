add_subdirectory(geometry)
add_subdirectory(nn)
add_subdirectory(detectors)
