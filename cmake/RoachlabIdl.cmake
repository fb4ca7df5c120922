# roachlab_generate_idl(TARGET <lib> IDL <file.idl> [...])
# Runs fastddsgen at build time on each IDL file and builds the generated C++ into one library.
# The output depends on the IDL files, so editing an IDL regenerates and rebuilds it.

find_program(ROACHLAB_FASTDDSGEN fastddsgen)
find_program(ROACHLAB_JAVA java)
if(NOT ROACHLAB_FASTDDSGEN)
  message(FATAL_ERROR
    "fastddsgen not found. roachlab generates its topic types from idl/ with fastddsgen 2.3.\n"
    "Install it with:  sudo deploy/setup.sh   (or: apt-get install fastddsgen)")
endif()
if(NOT ROACHLAB_JAVA)
  message(FATAL_ERROR
    "java not found: fastddsgen needs a Java runtime.\n"
    "Install it with:  sudo deploy/setup.sh   (or: apt-get install default-jre-headless)")
endif()

function(roachlab_generate_idl)
  cmake_parse_arguments(ARG "" "TARGET" "IDL" ${ARGN})
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
  set(gen_sources "")
  foreach(idl IN LISTS ARG_IDL)
    get_filename_component(idl_abs "${idl}" ABSOLUTE)
    get_filename_component(stem "${idl}" NAME_WE)
    set(outs "${out_dir}/${stem}.h" "${out_dir}/${stem}.cxx"
             "${out_dir}/${stem}PubSubTypes.h" "${out_dir}/${stem}PubSubTypes.cxx")
    add_custom_command(
      OUTPUT ${outs}
      COMMAND ${CMAKE_COMMAND} -E make_directory "${out_dir}"
      COMMAND ${ROACHLAB_FASTDDSGEN} -replace -d "${out_dir}" "${idl_abs}"
      DEPENDS "${idl_abs}"
      COMMENT "fastddsgen ${stem}.idl"
      VERBATIM)
    list(APPEND gen_sources "${out_dir}/${stem}.cxx" "${out_dir}/${stem}PubSubTypes.cxx")
  endforeach()
  add_library(${ARG_TARGET} STATIC ${gen_sources})
  # Generated code is exempt from the project's warning set.
  target_include_directories(${ARG_TARGET} SYSTEM PUBLIC "${out_dir}")
  target_link_libraries(${ARG_TARGET} PUBLIC fastrtps fastcdr)
  target_compile_options(${ARG_TARGET} PRIVATE -w)
endfunction()
