# The command-line support weft-cli and the benchmark programs share: the argument parser, the
# command table that gives the help text, and the progress line.
add_library(weft_cli STATIC cli/Arguments.cpp cli/CommandTable.cpp cli/ProgressLine.cpp)
target_include_directories(weft_cli PUBLIC cli)
target_link_libraries(weft_cli PUBLIC weft_common)
target_compile_options(weft_cli PRIVATE ${WEFT_WARNINGS})

add_executable(weft-cli weft-cli/main.cpp weft-cli/Commands.cpp weft-cli/ModelCommands.cpp
               weft-cli/SyntheticCommands.cpp weft-cli/FarmCommands.cpp
               weft-cli/OptionValues.cpp)
target_link_libraries(weft-cli PRIVATE weft_core weft_cli)
target_compile_options(weft-cli PRIVATE ${WEFT_WARNINGS})
install(TARGETS weft-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(WEFT_BUILD_GUI)
  add_executable(weft weft/main.cpp)
  target_link_libraries(weft PRIVATE weft_ui)
  target_compile_options(weft PRIVATE ${WEFT_WARNINGS})
  install(TARGETS weft RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
