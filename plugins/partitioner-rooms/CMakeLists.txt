semap_add_plugin(semap_partitioner_rooms CATEGORY partitioner NAME rooms SOURCES rooms.cpp)
