# daemon
add_subdirectory(loader)
