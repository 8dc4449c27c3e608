# server/ws — WebSocket sessions: telemetry fan-out (bounded queues), operator commands, lease.
add_library(bisnav_ws STATIC telemetry_hub.cpp websocket_session.cpp ws_commands.cpp)
target_link_libraries(bisnav_ws PUBLIC bisnav_http PRIVATE spdlog::spdlog bisnav_warnings)
