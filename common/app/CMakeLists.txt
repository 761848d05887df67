# App layer shared by the programs: signals, common config sections, main wrapper.
add_library(cooptraj_app src/app.cpp src/subcommands.cpp)
add_library(cooptraj::app ALIAS cooptraj_app)
target_include_directories(cooptraj_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_app PUBLIC cooptraj::config cooptraj::dds cooptraj::geodesy cooptraj::log CLI11::CLI11)
cooptraj_set_warnings(cooptraj_app)
