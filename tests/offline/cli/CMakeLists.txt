# The `mixsup` tool end to end, as a user runs it: ctest starts the program (under the
# cross-compiling emulator where there is one) and checks what it prints.
set(_kitti ${PROJECT_SOURCE_DIR}/../shared/data/kitti)
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)

function(cli_test name regex)
  add_test(NAME cli.${name} COMMAND mixsup ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}" LABELS offline)
endfunction()

cli_test(help "Subcommands:.*sim.*labels.*stats.*render.*train.*detect.*eval.*export.*compare.*pseudo.*autolabel.*pq"
         --help)
cli_test(sim_help "--preset.*default" sim --help)
cli_test(stats_kitti "frames +6.*\\| Car \\| 5 \\|.*\\| Cyclist \\| 1 \\|.*\\| Pedestrian \\| 2 \\|"
         stats ${_kitti})
cli_test(stats_missing_dir "does not exist" stats ${_work}/no-such-dir)
cli_test(unknown_preset "mixsup sim: error: .*no-such-preset" sim --out ${_work}/x --preset
         no-such-preset)
cli_test(unknown_sensor "mixsup sim: error: unknown sensor 'no-such'.*vlp16" sim --out
         ${_work}/x --sensor no-such)
cli_test(sim_vlp16 "sensor vlp16, points 1.95 m above the road" sim --out ${_work}/vlp16
         --frames 1 --sensor vlp16 --mount-height 1.95)
set_tests_properties(cli.sim_vlp16 PROPERTIES FIXTURES_REQUIRED cli_work)
cli_test(sim_randomized "sensor randomized, points 1.73 m above the road" sim --out
         ${_work}/randomized --frames 1 --sensor randomized --preset street)
set_tests_properties(cli.sim_randomized PROPERTIES FIXTURES_REQUIRED cli_work)
cli_test(sim_split_test "preset 'default' \\(seed 3000," sim --out ${_work}/split-test --frames 1
         --split test)
set_tests_properties(cli.sim_split_test PROPERTIES FIXTURES_REQUIRED cli_work)
cli_test(sim_split_unknown "error: unknown split 'tests'" sim --out ${_work}/x --split tests)
cli_test(sim_split_and_seed "excludes" sim --out ${_work}/x --split train --seed 4)
# The labels as results (no score column: score 1): every valid object found, nothing false.
cli_test(operating_points_labels
         "\\| Car \\| 0.50 \\| 3 \\| 3 \\| 0 \\| 100.0 % \\| 100.0 % \\| 0.00 \\|.*\\| Pedestrian \\| 0.30 \\| 2 \\| 2 \\| 0 \\|"
         operating-points --data ${_kitti} --results ${_kitti}/label_2)
cli_test(operating_points_bad_score "error: --scores: 'x' is not a number" operating-points
         --data ${_kitti} --results ${_kitti}/label_2 --scores 0.3,x)
cli_test(sim_randomized_mount "error: --mount-height cannot be combined with --sensor randomized"
         sim --out ${_work}/x --sensor randomized --mount-height 1.5)
cli_test(labels_bad_mode "mixsup labels: error: --mode" labels --data ${_kitti} --out
         ${_work}/bad.json --mode halves)
cli_test(render_kitti "wrote .*kitti000000.png" render --data ${_kitti} --frame 000000 --ahead
         --colour intensity --out ${_work}/kitti000000.png)
set_tests_properties(cli.render_kitti PROPERTIES FIXTURES_REQUIRED cli_work)
set_tests_properties(cli.labels_bad_mode PROPERTIES FIXTURES_REQUIRED cli_work)
add_test(NAME cli.make_work_dir COMMAND ${CMAKE_COMMAND} -E make_directory ${_work})
set_tests_properties(cli.make_work_dir PROPERTIES FIXTURES_SETUP cli_work)
# Automatic labels end to end: the simulated camera's masks, autolabel, pq; and bad masks.
cli_test(autolabel_help "--masks.*--clean-up.*--no-sar" autolabel --help)
cli_test(sim_masks "wrote the front camera's masks \\(png, mask seed 3, calibration error 5 cm" sim
         --out ${_work}/masks-data --frames 1 --seed 3 --masks ${_work}/masks --mask-seed 3
         --calib-error-cm 5)
set_tests_properties(cli.sim_masks PROPERTIES FIXTURES_REQUIRED cli_work FIXTURES_SETUP cli_masks)
cli_test(autolabel_sim "clusters +[1-9][0-9]* \\(automatic [1-9]" autolabel --data
         ${_work}/masks-data --masks ${_work}/masks --out ${_work}/auto.json)
set_tests_properties(cli.autolabel_sim PROPERTIES FIXTURES_REQUIRED cli_masks FIXTURES_SETUP cli_auto)
cli_test(pq_sim "class +TP +FP +FN +SQ +RQ +PQ.*Car.*mean" pq --data ${_work}/masks-data --labels
         ${_work}/auto.json)
set_tests_properties(cli.pq_sim PROPERTIES FIXTURES_REQUIRED cli_auto)
cli_test(autolabel_no_masks "error: no masks for frame .000000." autolabel --data
         ${_work}/masks-data --masks ${_work}/no-masks --out ${_work}/x.json)
set_tests_properties(cli.autolabel_no_masks PROPERTIES FIXTURES_REQUIRED cli_masks)
cli_test(autolabel_clean_up_kitti "clean-up needs per-point truth" autolabel --data ${_kitti}
         --masks ${_work}/masks --out ${_work}/y.json --clean-up misses --image-width 1242
         --image-height 375)

# sim -> stats -> labels -> render on a small synthetic set: the whole offline chain.
add_test(NAME cli.pipeline
         COMMAND ${CMAKE_COMMAND} -DMIXSUP=$<TARGET_FILE:mixsup>
                 "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DWORK=${_work}/pipeline
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/pipeline.cmake)
set_tests_properties(cli.pipeline PROPERTIES LABELS offline TIMEOUT 600)

# labels -> train (stopped and resumed) -> export -> detect -> eval -> compare -> render.
add_test(NAME cli.detector
         COMMAND ${CMAKE_COMMAND} -DMIXSUP=$<TARGET_FILE:mixsup>
                 "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DWORK=${_work}/detector
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/detector.cmake)
set_tests_properties(cli.detector PROPERTIES LABELS offline TIMEOUT 900)

# mpirun -np N mixsup train (issue 27, section 3), where the build has MPI: the numbers of one
# process bit for bit, exact resume, and a failing rank ending the job. As root, OpenMPI wants
# the two ALLOW variables; --oversubscribe lets 4 ranks share fewer cores.
if(MIXSUP_WITH_MPI AND MPIEXEC_EXECUTABLE AND NOT CMAKE_CROSSCOMPILING)
  foreach(mode exact resume fails)
    add_test(NAME cli.mpi_${mode}
             COMMAND ${CMAKE_COMMAND} -DMIXSUP=$<TARGET_FILE:mixsup> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                     -DNUMPROC_FLAG=${MPIEXEC_NUMPROC_FLAG}
                     -DMODE=${mode} -DWORK=${_work}/mpi_${mode}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi_train.cmake)
    set_tests_properties(cli.mpi_${mode} PROPERTIES LABELS "offline;mpi" TIMEOUT 180
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=0")
  endforeach()
endif()
