# Runs sim, stats, labels and render in a fresh folder and checks each one's output.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

include(${CMAKE_CURRENT_LIST_DIR}/run_mixsup.cmake)

run("wrote 3 frames of preset 'default'" sim --out ${WORK}/data --frames 3 --seed 7)
run("frames +3 \\(with point labels\\).*\\| Car \\|" stats ${WORK}/data)
run("boxes .*clusters .*cost .*cluster mIoU" labels --data ${WORK}/data --out
    ${WORK}/labels.json --mode box_share --share 0.1 --noise 0 --seed 3)
run("wrote .*sim.png .*clusters" render --data ${WORK}/data --frame 000001 --labels
    ${WORK}/labels.json --out ${WORK}/sim.png)
if(NOT EXISTS ${WORK}/sim.png)
  message(FATAL_ERROR "render wrote no PNG")
endif()

# The same seed makes the same bytes.
run("wrote 1 frames" sim --out ${WORK}/again --frames 1 --first 1 --seed 7)
file(SHA256 ${WORK}/data/velodyne/000001.bin first)
file(SHA256 ${WORK}/again/velodyne/000001.bin second)
if(NOT first STREQUAL second)
  message(FATAL_ERROR "frame 000001 differs between two runs with seed 7")
endif()
