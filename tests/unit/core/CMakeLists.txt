noctua_add_test(core_test GUARDED SOURCES option_set_test.cpp option_binding_test.cpp sha256_test.cpp parallel_test.cpp LIBS noctua_core)
