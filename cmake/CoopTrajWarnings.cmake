# cooptraj_set_warnings(<target>)
# The one warning set every CoopTraj target compiles with.
# -Wno-restrict: GCC 12 reports false positives inside libstdc++'s std::string
# at -O2 (GCC bug 105329); it flags no code of ours.
function(cooptraj_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
      -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough>
    $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CXX_COMPILER_ID:GNU>>:-Wno-restrict>
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wpedantic -Wshadow>)
endfunction()

# Generated code is compiled without our warning set (it is not ours to fix).
function(cooptraj_quiet_generated target)
  target_compile_options(${target} PRIVATE -w)
endfunction()
