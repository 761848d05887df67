# COOPTRAJ_SANITIZE=<list> (e.g. address,undefined or thread): every target of
# this project compiles and links with -fsanitize=<list> -fno-omit-frame-pointer;
# with undefined, -fno-sanitize-recover=undefined makes a UBSan finding end the
# program (and fail its test) instead of printing and going on. The libFuzzer
# harnesses (cmake/CoopTrajFuzz.cmake) are not built in such a folder: they are
# clang builds with their own sanitizers. Runtime options and suppressions:
# tools/sanitize/ (set by `./run test --sanitize`).
if(COOPTRAJ_SANITIZE)
  string(REPLACE "," ";" _cooptraj_sanitizers "${COOPTRAJ_SANITIZE}")
  foreach(s IN LISTS _cooptraj_sanitizers)
    if(NOT s MATCHES "^(address|undefined|thread|leak)$")
      message(FATAL_ERROR "COOPTRAJ_SANITIZE: unknown sanitizer '${s}' (address, undefined, thread, leak)")
    endif()
  endforeach()
  if("thread" IN_LIST _cooptraj_sanitizers AND ("address" IN_LIST _cooptraj_sanitizers
                                                OR "leak" IN_LIST _cooptraj_sanitizers))
    message(FATAL_ERROR "COOPTRAJ_SANITIZE: thread cannot be combined with address or leak")
  endif()
  set(_cooptraj_san_flags -fsanitize=${COOPTRAJ_SANITIZE} -fno-omit-frame-pointer)
  if("undefined" IN_LIST _cooptraj_sanitizers)
    list(APPEND _cooptraj_san_flags -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${_cooptraj_san_flags})
  add_link_options(${_cooptraj_san_flags})
  message(STATUS "CoopTraj: sanitizers ${COOPTRAJ_SANITIZE} (${_cooptraj_san_flags})")
endif()
