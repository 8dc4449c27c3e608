add_subdirectory(sim)
add_subdirectory(can)
add_subdirectory(laser)
