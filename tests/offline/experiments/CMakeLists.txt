# offline/experiments: the tools that turn training runs into the tables of docs/RESULTS.md.
add_test(NAME experiments.seed_table
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/seed_table_test.sh
                 ${PROJECT_SOURCE_DIR}/offline/experiments/seed_table.py)
set_tests_properties(experiments.seed_table PROPERTIES LABELS offline SKIP_RETURN_CODE 77)
