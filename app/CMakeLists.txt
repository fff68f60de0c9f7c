add_executable(weft-cli
  weft-cli/main.cpp
  weft-cli/Arguments.cpp
  weft-cli/ProgressLine.cpp)
target_link_libraries(weft-cli PRIVATE weft_core)
target_compile_options(weft-cli PRIVATE ${WEFT_WARNINGS})
install(TARGETS weft-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(WEFT_BUILD_GUI)
  add_executable(weft weft/main.cpp)
  target_link_libraries(weft PRIVATE weft_ui)
  target_compile_options(weft PRIVATE ${WEFT_WARNINGS})
  install(TARGETS weft RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
