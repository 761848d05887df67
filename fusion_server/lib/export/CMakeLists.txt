# Dataset exports of the output table: NGSIM trajectories and highD's three
# files, with car-following relations from the lane graph. Pure: no files.
add_library(cooptraj_export src/trajectory_export.cpp)
add_library(cooptraj::export ALIAS cooptraj_export)
target_include_directories(cooptraj_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_export PUBLIC cooptraj::output cooptraj::worldmodel)
cooptraj_set_warnings(cooptraj_export)
