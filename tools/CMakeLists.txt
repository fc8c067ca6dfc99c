add_subdirectory(shoal)
add_subdirectory(bench)
