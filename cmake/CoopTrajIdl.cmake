# cooptraj_generate_idl(<name> <idl-file>)
# Generates type support for both DDS vendors at build time into separate
# directories (both tools name their output <stem>.h) and defines two targets:
#   <name>_fastdds  - fastddsgen C++ types + PubSubTypes (links fastrtps, fastcdr)
#   <name>_cyclone  - idlc C types + topic descriptors (links CycloneDDS::ddsc)
# Generated code lives only in the build tree.
function(cooptraj_generate_idl name idl_file)
  get_filename_component(idl_abs ${idl_file} ABSOLUTE)
  get_filename_component(stem ${idl_file} NAME_WE)
  set(fast_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
  set(cyc_dir ${CMAKE_CURRENT_BINARY_DIR}/cyclone)

  find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
  set(fast_out ${fast_dir}/${stem}.cxx ${fast_dir}/${stem}.h
               ${fast_dir}/${stem}PubSubTypes.cxx ${fast_dir}/${stem}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${fast_out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_dir}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -d ${fast_dir} ${idl_abs} > ${fast_dir}/fastddsgen.log
    DEPENDS ${idl_abs}
    COMMENT "fastddsgen ${stem}.idl"
    VERBATIM)
  add_library(${name}_fastdds STATIC ${fast_out})
  target_include_directories(${name}_fastdds SYSTEM PUBLIC ${fast_dir})
  target_link_libraries(${name}_fastdds PUBLIC fastrtps fastcdr)
  cooptraj_quiet_generated(${name}_fastdds)

  find_program(IDLC_EXECUTABLE idlc REQUIRED)
  set(cyc_out ${cyc_dir}/${stem}.c ${cyc_dir}/${stem}.h)
  add_custom_command(
    OUTPUT ${cyc_out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_dir}
    COMMAND ${IDLC_EXECUTABLE} -x final -o ${cyc_dir} ${idl_abs}
    DEPENDS ${idl_abs}
    COMMENT "idlc ${stem}.idl"
    VERBATIM)
  add_library(${name}_cyclone STATIC ${cyc_out})
  target_include_directories(${name}_cyclone SYSTEM PUBLIC ${cyc_dir})
  target_link_libraries(${name}_cyclone PUBLIC CycloneDDS::ddsc)
  cooptraj_quiet_generated(${name}_cyclone)
endfunction()
