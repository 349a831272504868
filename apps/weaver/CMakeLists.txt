add_executable(weaver main.cc)
target_compile_options(weaver PRIVATE ${WEAVER_WARNINGS})
target_link_libraries(weaver PRIVATE weaver::common CLI11::CLI11 nlohmann_json::nlohmann_json)
