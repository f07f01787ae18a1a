add_subdirectory(sgd)
add_subdirectory(adam)
add_subdirectory(rmsprop)
