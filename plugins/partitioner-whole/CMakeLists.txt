semap_add_plugin(semap_partitioner_whole CATEGORY partitioner NAME whole SOURCES whole.cpp)
