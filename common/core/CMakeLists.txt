add_library(cooptraj_common
  src/status.cpp
  src/clock.cpp
  src/geometry.cpp
  src/oriented_box.cpp
  src/messages.cpp
  src/assignment.cpp
  src/csv.cpp
  src/stamp_source.cpp)
add_library(cooptraj::common ALIAS cooptraj_common)
target_include_directories(cooptraj_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_common PUBLIC Eigen3::Eigen)
cooptraj_set_warnings(cooptraj_common)
