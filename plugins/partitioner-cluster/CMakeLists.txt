semap_add_plugin(semap_partitioner_cluster CATEGORY partitioner NAME cluster SOURCES cluster.cpp)
