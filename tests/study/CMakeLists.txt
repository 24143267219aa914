# fdcosim study (tools/study.py): the analysis on synthetic numbers, the
# refusal of a bad study before anything runs, and a whole study of the tiny
# pull-out through the launcher (resumed after it is killed). Debian's
# python3 has numpy, h5py and matplotlib (tools/setup-debian.sh).
find_program(FDCOSIM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FDCOSIM_PYTHON)
  find_program(FDCOSIM_PYTHON python3 REQUIRED)
endif()
set(tiny_case ${PROJECT_SOURCE_DIR}/tests/end_to_end/pullout_tiny.toml)
add_test(NAME study.analysis
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_study_analysis.py ${PROJECT_SOURCE_DIR}/tools)
set_tests_properties(study.analysis PROPERTIES LABELS study TIMEOUT 60)
add_test(NAME study.validation
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_study_validation.py
                 ${CMAKE_BINARY_DIR}/bin ${tiny_case} ${CMAKE_CURRENT_BINARY_DIR}/validation_work)
set_tests_properties(study.validation PROPERTIES LABELS study TIMEOUT 120)
add_test(NAME study.runner
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_study_runner.py
                 ${CMAKE_BINARY_DIR}/bin ${tiny_case} ${CMAKE_CURRENT_BINARY_DIR}/runner_work)
set_tests_properties(study.runner PROPERTIES LABELS study TIMEOUT 600)
