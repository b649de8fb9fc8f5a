floorbench_add_test(tools cli SOURCES cli_test.cc DEPS floorbench_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_tools_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>")
add_dependencies(test_tools_cli floorbench)
