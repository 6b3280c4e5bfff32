# `mpirun -np N mixsup train` against one process (issue 27, section 3), on a tiny synthetic set
# and the small model of detector.cmake. MODE:
#   exact   2 and 4 ranks write the checkpoint, the log and the weights of one process with the
#           same replicas, byte for byte
#   resume  stopped and resumed under mpirun == the straight one-process run
#   fails   a rank that throws at step 2, a rank whose data folder is missing, and replicas the
#           ranks cannot share: the job ends non-zero within the timeout, with the rank's message
# MPIEXEC: mpirun, NUMPROC_FLAG: its -np, MIXSUP: the tool.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
include(${CMAKE_CURRENT_LIST_DIR}/run_mixsup.cmake)

file(WRITE ${WORK}/model.json [=[
{"grid": {"x_min": 0, "x_max": 25.6, "y_min": -12.8, "y_max": 12.8, "pillar": 0.32},
 "capacity": {"max_pillars": 6400},
 "backbone": {"pfn_channels": 8, "channels": [8, 16, 16], "convs": [0, 1, 1],
              "up_channels": 8, "head_channels": 16, "bn_momentum": 0.1}}
]=])
run("wrote 4 frames" sim --out ${WORK}/data --frames 4 --seed 21)
run("cost" labels --data ${WORK}/data --out ${WORK}/labels.json --share 0.5 --seed 1)
set(common --labels ${WORK}/labels.json --config ${WORK}/model.json --epochs 2 --threads 1
    --log-every 1)

# mpi(NP EXPECT RESULT_VAR ARGS...): mpirun -np NP mixsup ARGS, stdout + stderr into ${RESULT_VAR}
# and its exit code into ${RESULT_VAR}_rc; a run over 60 s is a hang and fails the test.
function(mpi np out_var)
  execute_process(COMMAND ${MPIEXEC} --oversubscribe ${NUMPROC_FLAG} ${np} ${MIXSUP} ${ARGN} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE out TIMEOUT 60)
  message(STATUS "mpirun -np ${np} mixsup ${ARGN} -> ${rc}\n${out}")
  if(rc MATCHES "timeout")
    message(FATAL_ERROR "mpirun -np ${np} mixsup ${ARGN} hung: ${out}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
  set(${out_var}_rc "${rc}" PARENT_SCOPE)
endfunction()

function(expect_same_files a b)
  foreach(f checkpoint.bin train_log.tsv weights.mixsupw)
    file(SHA256 ${a}/${f} ha)
    file(SHA256 ${b}/${f} hb)
    if(NOT ha STREQUAL hb)
      message(FATAL_ERROR "${a}/${f} and ${b}/${f} differ")
    endif()
  endforeach()
endfunction()

if(MODE STREQUAL "exact")
  foreach(replicas 2 4)
    set(train train --data ${WORK}/data ${common} --batch ${replicas} --replicas ${replicas})
    run("trained [0-9]+ steps" ${train} --out ${WORK}/one_${replicas})
    foreach(np 2 4)
      if(np GREATER replicas)
        continue()
      endif()
      mpi(${np} out ${train} --out ${WORK}/np${np}_${replicas})
      if(NOT out_rc EQUAL 0 OR NOT out MATCHES "trained [0-9]+ steps")
        message(FATAL_ERROR "mpirun -np ${np} exited ${out_rc}")
      endif()
      string(REGEX MATCHALL "trained [0-9]+ steps" said "${out}")
      list(LENGTH said times)
      if(NOT times EQUAL 1)
        message(FATAL_ERROR "${times} ranks printed the result; rank 0 alone should")
      endif()
      expect_same_files(${WORK}/one_${replicas} ${WORK}/np${np}_${replicas})
    endforeach()
  endforeach()
elseif(MODE STREQUAL "resume")
  set(train train --data ${WORK}/data ${common} --batch 2 --replicas 2)
  run("trained 4 steps" ${train} --out ${WORK}/straight)
  mpi(2 out ${train} --out ${WORK}/resumed --stop-after 3)
  if(NOT out_rc EQUAL 0 OR NOT out MATCHES "stopped after step 3")
    message(FATAL_ERROR "the stopped run exited ${out_rc}")
  endif()
  mpi(2 out ${train} --out ${WORK}/resumed)
  if(NOT out_rc EQUAL 0 OR NOT out MATCHES "trained 4 steps \\(resumed\\)")
    message(FATAL_ERROR "the resumed run exited ${out_rc}")
  endif()
  expect_same_files(${WORK}/straight ${WORK}/resumed)
elseif(MODE STREQUAL "fails")
  set(ENV{MIXSUP_TEST_FAIL_AT_STEP} "1:2")
  mpi(2 out train --data ${WORK}/data ${common} --batch 2 --replicas 2 --out ${WORK}/throws)
  unset(ENV{MIXSUP_TEST_FAIL_AT_STEP})
  if(out_rc EQUAL 0 OR NOT out MATCHES "mixsup train: rank 1 of 2: error: failing at step 2")
    message(FATAL_ERROR "a throwing rank 1: exit ${out_rc}, no rank message")
  endif()
  # Rank 1 on a missing folder (MPMD: two programs, one per rank) while rank 0 goes on into
  # the first exchange and waits there.
  mpi(1 out train --data ${WORK}/data ${common} --batch 2 --replicas 2 --out ${WORK}/missing
      : ${NUMPROC_FLAG} 1 ${MIXSUP} train --data ${WORK}/no-such-data ${common} --batch 2 --replicas 2
      --out ${WORK}/missing)
  if(out_rc EQUAL 0 OR NOT out MATCHES "mixsup train: rank 1 of 2: error: [^\n]*no-such-data")
    message(FATAL_ERROR "rank 1 without data: exit ${out_rc}, no rank message")
  endif()
  mpi(2 out train --data ${WORK}/data ${common} --batch 3 --replicas 3 --out ${WORK}/uneven)
  if(out_rc EQUAL 0 OR NOT out MATCHES "3 replicas cannot be split over 2 processes")
    message(FATAL_ERROR "3 replicas on 2 ranks: exit ${out_rc}, no clear message")
  endif()
  if(EXISTS ${WORK}/uneven/checkpoint.bin)
    message(FATAL_ERROR "3 replicas on 2 ranks trained before refusing")
  endif()
else()
  message(FATAL_ERROR "mpi_train.cmake: unknown MODE '${MODE}'")
endif()
