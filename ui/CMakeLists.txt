# weft_ui: the Qt widgets and the thin adapters between them and weft_core.
add_library(weft_ui STATIC
  ImageConversion.cpp
  ClipViewer.cpp
  Timeline.cpp
  JobRunner.cpp
  FitController.cpp
  LossChart.cpp
  FitPanel.cpp
  ExportDialog.cpp
  ImportDialog.cpp
  FootageDialog.cpp
  EstimateDialog.cpp
  MaskEditor.cpp
  TexturePanel.cpp
  Preferences.cpp
  GpuPreview.cpp
  ProjectDocument.cpp
  ProjectSession.cpp
  PlacementTool.cpp
  TextureLoader.cpp
  FramePresenter.cpp
  MaskTools.cpp
  MainMenus.cpp
  ClipJobs.cpp
  ClipPanel.cpp
  MainWindow.cpp)
target_include_directories(weft_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(weft_ui PUBLIC weft_core Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Charts Qt6::Concurrent)
target_compile_options(weft_ui PRIVATE ${WEFT_WARNINGS})
set_target_properties(weft_ui PROPERTIES AUTOMOC ON)
# The preview's GLSL, compiled into the program (shaders/README.md).
qt_add_resources(weft_ui weft_shaders PREFIX /shaders BASE ${CMAKE_SOURCE_DIR}/shaders
  FILES ${CMAKE_SOURCE_DIR}/shaders/fullscreen.vert ${CMAKE_SOURCE_DIR}/shaders/retexture.frag)
# Help ▸ Getting Started shows this page of the docs.
qt_add_resources(weft_ui weft_help PREFIX /help BASE ${CMAKE_SOURCE_DIR}/docs
  FILES ${CMAKE_SOURCE_DIR}/docs/getting-started.md)
target_compile_definitions(weft_ui PRIVATE WEFT_TEXTURE_SHELF="${CMAKE_SOURCE_DIR}/resources/textures")
