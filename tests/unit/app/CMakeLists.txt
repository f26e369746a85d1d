noctua_add_test(app_test GUARDED SOURCES reproducible_test.cpp LIBS noctua_app)
