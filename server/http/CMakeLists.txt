# server/http — Boost.Beast listener, HTTP sessions, router, REST handlers, static files, auth.
# openapi.json is embedded as a byte array at build time (served at /api/v1/openapi.json).
set(BISNAV_OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi_doc.cpp)
add_custom_command(
  OUTPUT ${BISNAV_OPENAPI_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json -DOUT=${BISNAV_OPENAPI_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  COMMENT "Embedding openapi.json")

add_library(bisnav_http STATIC
  http_types.cpp
  auth.cpp
  control_lease.cpp
  router.cpp
  static_files.cpp
  server_context.cpp
  status_json.cpp
  api_routes.cpp
  api_routes_nav.cpp
  http_session.cpp
  listener.cpp
  ${BISNAV_OPENAPI_CPP}
)
target_link_libraries(bisnav_http
  PUBLIC bisnav_core bisnav_mission Boost::boost nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::SODIUM spdlog::spdlog bisnav_warnings)
# beast::string_view = std::string_view (Boost 1.74 defaults to boost::string_view).
target_compile_definitions(bisnav_http PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)
