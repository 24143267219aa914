# fdcosim calibrate on a pull-out (tools/calibrate_interface.py): the search
# on synthetic monotone functions, the refusal of bad input before anything
# runs (and the dispatch by scene), and a calibration of the tiny pull-out
# through the launcher, resumed (fdcosim_python_test: tests/CMakeLists.txt).
fdcosim_python_test(calibrate.search calibrate 60 test_calibrate_search.py ${PROJECT_SOURCE_DIR}/tools)
fdcosim_python_test(calibrate.validation calibrate 120 test_calibrate_validation.py
                    ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}/tests/end_to_end/pullout_tiny.toml
                    ${PROJECT_SOURCE_DIR}/cases/triaxial_frs ${CMAKE_BINARY_DIR}/share/fdcosim
                    ${CMAKE_CURRENT_BINARY_DIR}/validation_work)
fdcosim_python_test(calibrate.tiny calibrate 300 test_calibrate_tiny.py
                    ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}/tests/end_to_end/pullout_tiny.toml
                    ${CMAKE_CURRENT_BINARY_DIR}/tiny_work)
