add_executable(test_case_reader test_case_reader.cpp)
target_link_libraries(test_case_reader PRIVATE fdcosim_case GTest::gtest_main)
gtest_discover_tests(test_case_reader PROPERTIES LABELS case)

# Every case of cases/ (and the chamber's slice) passes `fdcosim check`.
fdcosim_python_test(case.cases_check case 600 test_cases_check.py ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}/cases)
