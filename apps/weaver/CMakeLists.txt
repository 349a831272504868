add_executable(weaver main.cc robot_command.cc simulated_plant.cc)
target_compile_options(weaver PRIVATE ${WEAVER_WARNINGS})
target_link_libraries(weaver PRIVATE weaver::experiments weaver::hardware CLI11::CLI11)
