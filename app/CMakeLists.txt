add_executable(retinaflaps main.cpp)
target_link_libraries(retinaflaps PRIVATE retinaflaps_lib)
install(TARGETS retinaflaps RUNTIME DESTINATION bin)
