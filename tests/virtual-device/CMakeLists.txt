add_subdirectory(rtl)
add_subdirectory(analog)
add_subdirectory(node)
