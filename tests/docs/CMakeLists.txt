# docs/validation.md is generated (tools/validation_doc.py): render on a
# fixture history gives the expected tables, record reads a summary.json as
# the report writes it, and the committed page is the render of the
# committed history and template (fdcosim_python_test: tests/CMakeLists.txt).
fdcosim_python_test(docs.validation_page docs 60 test_validation_doc.py ${PROJECT_SOURCE_DIR})
