set(RADSEARCH_TEST_DEFS RADSEARCH_LAYOUT_DIR="${RADSEARCH_LAYOUT_DIR}")

radsearch_test(common_status_macros_test SOURCES status_macros_test.cc LIBS radsearch_status)

radsearch_test(common_command_line_test SOURCES command_line_test.cc LIBS radsearch_command_line)
target_compile_definitions(common_command_line_test PRIVATE ${RADSEARCH_TEST_DEFS})
radsearch_test(common_number_text_test SOURCES number_text_test.cc)
