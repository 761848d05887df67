# The live view's Foxglove WebSocket server with a real WebSocket client (C++17, as websocketpp 0.8 needs).
find_package(websocketpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
cooptraj_add_unit_test(test_viz_server
  SOURCES test_viz_server.cpp
  LIBS cooptraj_viz websocketpp::websocketpp Boost::headers nlohmann_json::nlohmann_json Threads::Threads
  TIMEOUT 60)
set_target_properties(test_viz_server PROPERTIES CXX_STANDARD 17)

# The live view's messages and page (C++20, on the server runtime).
cooptraj_add_unit_test(test_viz_scene
  SOURCES test_viz_scene.cpp
  LIBS cooptraj::server_runtime nlohmann_json::nlohmann_json)
