noctua_add_test(app_test GUARDED SOURCES io_overlap_test.cpp reproducible_test.cpp LIBS noctua_app)
