# probekit_embed_files(<target> NAMESPACE <ns> FUNCTION <fn> BASE_DIR <dir> FILES <files...>)
# Turns each file into a byte array in one generated C++ source added to <target>, with a
# function `std::span<const EmbeddedFile> <ns>::<fn>()` listing them by their path relative to
# BASE_DIR ('/' separators). The bytes are copied as they are (hex, so no character in a file
# can break the literal), plus a terminating zero that the size does not count. The source is
# regenerated whenever one of the files changes, so an installed binary needs no copy of them.
set(PROBEKIT_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/probekit_embed_script.cmake)

function(probekit_embed_files target)
  cmake_parse_arguments(ARG "" "NAMESPACE;FUNCTION;BASE_DIR;HEADER" "FILES" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/${ARG_FUNCTION}.cpp)
  string(REPLACE ";" "|" files_arg "${ARG_FILES}")
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DNAMESPACE=${ARG_NAMESPACE} -DFUNCTION=${ARG_FUNCTION}
            -DBASE_DIR=${ARG_BASE_DIR} -DHEADER=${ARG_HEADER} "-DFILES=${files_arg}" -P ${PROBEKIT_EMBED_SCRIPT}
    DEPENDS ${ARG_FILES} ${PROBEKIT_EMBED_SCRIPT}
    COMMENT "Embedding ${ARG_FUNCTION} (${CMAKE_CURRENT_SOURCE_DIR})"
    VERBATIM)
  target_sources(${target} PRIVATE ${out})
endfunction()
