add_subdirectory(sim)
add_subdirectory(labels)
add_subdirectory(autolabel)
add_subdirectory(render)
add_subdirectory(eval)
# The browser annotator needs cpp-httplib (toolchain/install-deps); the vehicle's build has no
# use for it and its cross sysroot need not hold it.
if(NOT MIXSUP_VEHICLE_ONLY)
  add_subdirectory(annotate)
endif()
add_subdirectory(cli)
add_subdirectory(train)
