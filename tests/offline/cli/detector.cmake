# The detector's commands end to end on a tiny synthetic set: labels -> train (stopped, then
# resumed) -> export -> detect -> pseudo -> train -> eval -> compare -> render with predictions,
# the direction output, translation-invariant weights on the full circle and anchor-pillar
# (train, resume, export, detect),
# and the refusal of a bad weights file. A small model config keeps it to seconds (and one
# thread: qemu-user on the build VMs cannot start threads).
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

include(${CMAKE_CURRENT_LIST_DIR}/run_mixsup.cmake)

file(WRITE ${WORK}/model.json [=[
{"grid": {"x_min": 0, "x_max": 25.6, "y_min": -12.8, "y_max": 12.8, "pillar": 0.32},
 "capacity": {"max_pillars": 6400},
 "backbone": {"pfn_channels": 8, "channels": [8, 16, 16], "convs": [0, 1, 1],
              "up_channels": 8, "head_channels": 16, "bn_momentum": 0.1}}
]=])
run("wrote 3 frames" sim --out ${WORK}/data --frames 3 --seed 21)
run("cost" labels --data ${WORK}/data --out ${WORK}/labels.json --share 0.5 --seed 1)
set(train train --data ${WORK}/data --labels ${WORK}/labels.json --out ${WORK}/run --config
    ${WORK}/model.json --epochs 2 --batch 2 --threads 1 --log-every 1)
run("stopped after step 1; rerun the same command to resume" ${train} --stop-after 1)
run("trained 2 steps \\(resumed\\).*weights.mixsupw" ${train})
run("exported .*checkpoint.bin \\(step 2\\)" export --run ${WORK}/run --out ${WORK}/again.mixsupw)
file(SHA256 ${WORK}/run/weights.mixsupw trained)
file(SHA256 ${WORK}/again.mixsupw exported)
if(NOT trained STREQUAL exported)
  message(FATAL_ERROR "export of the final checkpoint differs from the weights train wrote")
endif()
run("wrote 3 result files" detect --weights ${WORK}/run/weights.mixsupw --data ${WORK}/data
    --out ${WORK}/results)
# Self-training's label step, then training on its labels. The true boxes stand in for the
# predictions (label_2 reads as result files of score 1): every cluster becomes a pseudo box
# that is its object's box (3D IoU 1).
run("clusters   0\n.*Car +[1-9][0-9]* +1\\.000 +1\\.000 +100\\.0 %" pseudo --data ${WORK}/data
    --labels ${WORK}/labels.json --results ${WORK}/data/label_2 --out ${WORK}/labels_st.json)
run("trained [0-9]+ steps" train --data ${WORK}/data --labels ${WORK}/labels_st.json --out
    ${WORK}/run_st --config ${WORK}/model.json --epochs 1 --batch 2 --threads 1 --log-every 1)
# The direction output (a 2-bin classifier beside the yaw) through train, export and detect.
run("trained [0-9]+ steps" train --data ${WORK}/data --labels ${WORK}/labels.json --out
    ${WORK}/run_dir --config ${WORK}/model.json --direction --epochs 1 --batch 2 --threads 1
    --log-every 1)
file(READ ${WORK}/run_dir/model_config.json dir_config)
if(NOT dir_config MATCHES "\"direction_bins\": 2")
  message(FATAL_ERROR "--direction did not reach the model config: ${dir_config}")
endif()
run("wrote 3 result files" detect --weights ${WORK}/run_dir/weights.mixsupw --data ${WORK}/data
    --out ${WORK}/results_dir)
# Translation-invariant weights (no x, y among the pillar features) trained with full-turn
# rotations, exported onto the full circle: the config says so and detect finds boxes behind the
# sensor too. Weights with x and y refuse another grid.
run("trained [0-9]+ steps" train --data ${WORK}/data --labels ${WORK}/labels.json --out
    ${WORK}/run_ti --config ${WORK}/model.json --translation-invariant --rotation 180 --epochs 1
    --batch 2 --threads 1 --log-every 1)
file(READ ${WORK}/run_ti/model_config.json ti_config)
if(NOT ti_config MATCHES "\"absolute_xy\": false")
  message(FATAL_ERROR "--translation-invariant did not reach the model config: ${ti_config}")
endif()
run("exported .*step" export --run ${WORK}/run_ti --out ${WORK}/circle.mixsupw
    --grid=-25.6,25.6,-25.6,25.6 --max-pillars 12800)
run("wrote 3 result files" detect --weights ${WORK}/circle.mixsupw --data ${WORK}/data --out
    ${WORK}/results_circle --score-threshold 0.01)
file(GLOB circle_results ${WORK}/results_circle/*.txt)
set(behind 0)
foreach(f IN LISTS circle_results)
  file(STRINGS ${f} lines)
  foreach(line IN LISTS lines)
    # KITTI camera frame: z (the 14th field) is the distance ahead of the camera, which sits
    # 0.27 m ahead of the LiDAR; the front grid starts at the LiDAR.
    string(REPLACE " " ";" fields "${line}")
    list(GET fields 13 z)
    if(z LESS -2)
      math(EXPR behind "${behind} + 1")
    endif()
  endforeach()
endforeach()
if(behind EQUAL 0)
  message(FATAL_ERROR "the full-circle weights found nothing behind the sensor")
endif()
run_fails("pillar features hold the points' x and y" export --run ${WORK}/run --out
          ${WORK}/bad_circle.mixsupw --grid=-25.6,25.6,-25.6,25.6)
run_fails("multiple of 8" export --run ${WORK}/run_ti --out ${WORK}/bad_circle.mixsupw
          --grid=-25.6,25.6,-25.6,24.96)
# anchor-pillar (SECOND's head, MixSup's box-cluster IoU assignment) through train (stopped and
# resumed), export and detect: the run folder's config and the weights name the architecture.
set(train_anchor train --data ${WORK}/data --labels ${WORK}/labels.json --out ${WORK}/run_anchor
    --config ${WORK}/model.json --architecture anchor-pillar --epochs 2 --batch 2 --threads 1
    --log-every 1)
run("stopped after step 1" ${train_anchor} --stop-after 1)
run("trained 2 steps \\(resumed\\).*weights.mixsupw" ${train_anchor})
file(READ ${WORK}/run_anchor/model_config.json anchor_config)
if(NOT anchor_config MATCHES "\"architecture\": \"anchor-pillar\"")
  message(FATAL_ERROR "--architecture did not reach the model config: ${anchor_config}")
endif()
run("exported .*checkpoint.bin \\(step 2\\)" export --run ${WORK}/run_anchor --out
    ${WORK}/anchor.mixsupw)
file(SHA256 ${WORK}/run_anchor/weights.mixsupw anchor_trained)
file(SHA256 ${WORK}/anchor.mixsupw anchor_exported)
if(NOT anchor_trained STREQUAL anchor_exported)
  message(FATAL_ERROR "export of the anchor run's checkpoint differs from its trained weights")
endif()
# Format 1: the name follows the 64-byte preamble (read as hex: the preamble holds NUL bytes).
file(READ ${WORK}/anchor.mixsupw anchor_name OFFSET 64 LIMIT 14 HEX)
if(NOT anchor_name STREQUAL "616e63686f722d70696c6c617200")  # "anchor-pillar" and its padding
  message(FATAL_ERROR "the exported weights' header does not name anchor-pillar")
endif()
run("wrote 3 result files" detect --weights ${WORK}/anchor.mixsupw --data ${WORK}/data --out
    ${WORK}/results_anchor)
# auto: `mixsup sim` wrote eval_protocol.txt, so the synthetic rules; said before the table.
run("^protocol: synthetic \\(auto: [^\n]*eval_protocol.txt\\).*Car.*JSON summary" eval --data
    ${WORK}/data --results ${WORK}/results)
# The devkit's rules: 2D, AOS, BEV and 3D rows; the devkit's own RESULTS/data layout is read.
file(REMOVE_RECURSE ${WORK}/devkit_layout)
file(COPY ${WORK}/results/ DESTINATION ${WORK}/devkit_layout/data FILES_MATCHING PATTERN "*.txt")
run("^protocol: kitti \\(--protocol\\).*RESULTS/data layout.*\\| Car \\| 2D \\|.*\\| Car \\| AOS \\|.*\\| Car \\| 3D \\|.*JSON summary"
    eval --protocol kitti --data ${WORK}/data --results ${WORK}/devkit_layout --json
    ${WORK}/kitti.json)
file(READ ${WORK}/kitti.json kitti_json)
if(NOT kitti_json MATCHES "\"aos_r40\"")
  message(FATAL_ERROR "kitti.json has no AOS")
endif()
# Clear errors, before any evaluation.
run_fails("--json .*cannot be written" eval --protocol kitti --data ${WORK}/data --results
          ${WORK}/results --json ${WORK}/no-such-dir/e.json)
file(REMOVE_RECURSE ${WORK}/dir_as_file)
file(COPY ${WORK}/results/ DESTINATION ${WORK}/dir_as_file FILES_MATCHING PATTERN "*.txt")
file(REMOVE ${WORK}/dir_as_file/000000.txt)
file(MAKE_DIRECTORY ${WORK}/dir_as_file/000000.txt)
run_fails("000000.txt: is a directory" eval --protocol kitti --data ${WORK}/data --results
          ${WORK}/dir_as_file)
file(REMOVE_RECURSE ${WORK}/both)
file(COPY ${WORK}/results/ DESTINATION ${WORK}/both FILES_MATCHING PATTERN "*.txt")
file(MAKE_DIRECTORY ${WORK}/both/data)
run_fails("both result files .* and a data/ folder" eval --data ${WORK}/data --results ${WORK}/both
          --protocol kitti)
run_fails("--grid-of works on LiDAR-frame boxes" eval --protocol kitti --data ${WORK}/data
          --results ${WORK}/results --grid-of ${WORK}/run/weights.mixsupw)
run("IoU above Car 0.70.*\\| run \\| Car 3D.*\\| mix \\|" compare --data ${WORK}/data --weights
    ${WORK}/run/weights.mixsupw --run mix=${WORK}/results:${WORK}/labels.json)
run("IoU above Car 0.50, Pedestrian 0.25.*\\| mix \\|" compare --loose --data ${WORK}/data
    --weights ${WORK}/run/weights.mixsupw --run mix=${WORK}/results:${WORK}/labels.json)
run("wrote .*p.png .*predictions" render --data ${WORK}/data --frame 000000 --predictions
    ${WORK}/results --out ${WORK}/p.png)

# A corrupt weights file: a clear message and a non-zero exit.
file(WRITE ${WORK}/bad.mixsupw "not a weights file")
execute_process(COMMAND ${EMULATOR} ${MIXSUP} detect --weights ${WORK}/bad.mixsupw --data
                        ${WORK}/data --out ${WORK}/bad RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "bad.mixsupw")
  message(FATAL_ERROR "detect accepted a bad weights file (rc ${rc}): ${err}")
endif()
