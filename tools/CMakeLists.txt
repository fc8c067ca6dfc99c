add_subdirectory(shoal)
add_subdirectory(bench)
add_subdirectory(netdelay)
