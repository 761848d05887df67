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

# cooptraj_match_pcl_eigen(<target>): for a target whose sources include PCL
# headers. Under AddressSanitizer (__SANITIZE_ADDRESS__) Eigen allocates
# aligned memory with its own allocator (the offset stored in a byte before
# the block), while Debian's PCL library, built without sanitizers, allocates
# its point clouds' storage with glibc's malloc, which is already 16-byte
# aligned on LP64 (Eigen's alignment without AVX flags, as in our normal
# build). A cloud PCL resized and our code freed would be freed at the wrong
# address; these targets take PCL's setting. PCL is confined to such targets
# (one translation unit each), so no Eigen block crosses between the two
# settings. Nothing changes outside an address-sanitizer build.
function(cooptraj_match_pcl_eigen target)
  if("address" IN_LIST _cooptraj_sanitizers)
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endfunction()
