add_subdirectory(runtime)
add_subdirectory(http)
add_subdirectory(ws)
add_subdirectory(cli)
