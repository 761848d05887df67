# Bag storage (rosbag2-compatible sqlite3 files) and the cooptraj-bag program.
#   cooptraj_bag   - format logic (pure: schema, metadata.yaml, split, playback
#                    schedule) and the sqlite3 file adapter (BagWriter/BagReader)
#   cooptraj-bag   - record / info / play over DDS (app layer)
find_package(SQLite3 REQUIRED)

add_library(cooptraj_bag src/format.cpp src/playback.cpp src/storage.cpp src/player.cpp)
add_library(cooptraj::bag ALIAS cooptraj_bag)
target_include_directories(cooptraj_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_bag PUBLIC cooptraj::common PRIVATE SQLite::SQLite3 yaml-cpp)
cooptraj_set_warnings(cooptraj_bag)

add_executable(cooptraj-bag app/main.cpp app/bag_app.cpp app/cmd_record.cpp app/cmd_info.cpp app/cmd_play.cpp)
target_link_libraries(cooptraj-bag PRIVATE cooptraj::bag cooptraj::app cooptraj::dds cooptraj::log CLI11::CLI11)
cooptraj_set_warnings(cooptraj-bag)
