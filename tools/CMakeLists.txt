add_subdirectory(shoal)
