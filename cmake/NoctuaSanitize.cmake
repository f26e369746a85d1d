# noctua_apply_sanitizers() (called last in the top-level CMakeLists, after the
# PCH targets exist): with -DNOCTUA_SANITIZE=..., compiles every library and
# tool target instrumented. Test code (targets under tests/ and the tests' PCH)
# is compiled plain and only linked with the runtime: the code under test is
# instrumented either way, and instrumenting the GoogleTest-heavy test sources
# cost three times their plain compile, more than half of the sanitizer build.
#
# -DNOCTUA_SANITIZE_OMIT=null,alignment leaves those checks out of the list
# (scripts/test.sh does): UBSan's null and alignment checks instrument every
# pointer and reference use in the template-heavy sources and double their
# compile time (lib/app/tool.cpp: 35 s with them, 20 s without, 17 s with ASan
# alone). A null dereference still stops the run: ASan reports it as a SEGV.
set(NOCTUA_SANITIZE_OMIT "" CACHE STRING "Comma-separated sanitizer checks to leave out, e.g. null,alignment")

# Whether `target` (in `dir`) is test code: compiled plain in a sanitizer build.
function(noctua_is_test_code target dir out)
  if(target STREQUAL "noctua_pch_test" OR dir MATCHES "^${CMAKE_SOURCE_DIR}/tests(/|$)")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

function(noctua_apply_sanitizers)
  if(NOT NOCTUA_SANITIZE)
    return()
  endif()
  noctua_collect_targets("${CMAKE_SOURCE_DIR}" targets)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(dir ${t} SOURCE_DIR)
    noctua_is_test_code(${t} "${dir}" test_code)
    if(NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$" OR test_code)
      continue()
    endif()
    target_compile_options(${t} PRIVATE -fsanitize=${NOCTUA_SANITIZE} -fno-omit-frame-pointer
                                        -fno-sanitize-recover=all)
    if(NOCTUA_SANITIZE_OMIT)
      target_compile_options(${t} PRIVATE -fno-sanitize=${NOCTUA_SANITIZE_OMIT})
    endif()
  endforeach()
endfunction()
