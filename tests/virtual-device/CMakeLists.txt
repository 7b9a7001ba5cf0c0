add_subdirectory(rtl)
add_subdirectory(analog)
