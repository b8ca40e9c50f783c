# daemon
add_subdirectory(rt)
add_subdirectory(persist)
add_subdirectory(loader)
