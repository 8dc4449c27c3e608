# unit tests of http
bisnav_add_test(http_openapi_routes_test SOURCES openapi_routes_test.cpp LIBS bisnav_http)
bisnav_add_test(http_auth_test SOURCES auth_test.cpp LIBS bisnav_http)
bisnav_add_test(http_map_grid_json_test SOURCES map_grid_json_test.cpp LIBS bisnav_http)
