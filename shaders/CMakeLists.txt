# accrete_shaders: every *.vert / *.frag in this folder, embedded into the binary at build time so
# that the renderer never reads shader files at run time (the app runs from any directory).

file(GLOB ACCRETE_SHADER_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/*.frag
)
list(SORT ACCRETE_SHADER_FILES)

set(ACCRETE_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
add_custom_command(
  OUTPUT ${ACCRETE_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND}
    "-DOUTPUT=${ACCRETE_SHADER_CPP}"
    "-DSHADERS=${ACCRETE_SHADER_FILES}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${ACCRETE_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding shaders"
  VERBATIM
)

add_library(accrete_shaders STATIC ${ACCRETE_SHADER_CPP})
target_include_directories(accrete_shaders PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
accrete_set_warnings(accrete_shaders)
